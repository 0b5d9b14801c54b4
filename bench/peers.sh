# Sourced by the bench scripts that run a peer side by side.
#   export_peer REPO DEST PATH...   the peer's files at PATH... of REPO's HEAD (a clone or a bare
#                                   mirror) into DEST, a folder outside the repository
export_peer() {
  local repo="$1" dest="$2"
  shift 2
  git --git-dir="$(git -C "$repo" rev-parse --absolute-git-dir)" archive HEAD "$@" |
    tar -x -C "$dest"
}
