# Fuzz targets, one per reader (issue 17: every parser fuzzed). Each fuzz_<name>.cc defines
# LLVMFuzzerTestOneInput on the reader's real entry point; its contract is that any input ends
# in success or an idvo::InputError.
#
# Normal build (gcc, CI): each target is linked with replay_main.cc as idvo_fuzz_replay_<name>,
# and the CTest test Fuzz.<name> (label fuzz) replays its seed corpus corpus/<name>/ in seconds.
# With IDVO_FUZZ=ON (a clang build, scripts/fuzz.sh): idvo_fuzz_<name> are libFuzzer binaries,
# and every idvo library is built with ASan, UBSan (fatal) and libFuzzer's coverage.
option(IDVO_FUZZ "Build the libFuzzer targets idvo_fuzz_<name> (clang; see scripts/fuzz.sh)" OFF)
# The checkpoint target links LibTorch (slow to build and link): only with IDVO_WITH_TORCH.
option(IDVO_FUZZ_CHECKPOINT "Also build the checkpoint (LibTorch) fuzz target" ON)

set(IDVO_FUZZ_CORPUS "${CMAKE_CURRENT_SOURCE_DIR}/corpus")

if(IDVO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "IDVO_FUZZ=ON needs clang (-fsanitize=fuzzer): configure with "
                        "CC=clang CXX=clang++ (scripts/fuzz.sh does)")
  endif()
  # As IDVO_SANITIZE does (cmake/IdvoHelpers.cmake), on the settings every project target gets:
  # the libraries are instrumented too, so libFuzzer sees their coverage and the sanitizers
  # their bugs. UBSan findings abort (a report is a crash, not a log line).
  target_compile_options(idvo_build_settings INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer -gline-tables-only)
  target_link_options(idvo_build_settings INTERFACE -fsanitize=address,undefined)
endif()

# idvo_add_fuzz_target(NAME [SRCS ...] LINK_LIBS ...): fuzz_NAME.cc (and SRCS) as idvo_fuzz_NAME
# (IDVO_FUZZ) or idvo_fuzz_replay_NAME plus the test Fuzz.NAME.
function(idvo_add_fuzz_target NAME)
  cmake_parse_arguments(ARG "" "" "SRCS;LINK_LIBS" ${ARGN})
  if(IDVO_FUZZ)
    set(target idvo_fuzz_${NAME})
    add_executable(${target} fuzz_${NAME}.cc ${ARG_SRCS})
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    set(target idvo_fuzz_replay_${NAME})
    add_executable(${target} fuzz_${NAME}.cc replay_main.cc ${ARG_SRCS})
    add_test(NAME Fuzz.${NAME} COMMAND ${target} ${IDVO_FUZZ_CORPUS}/${NAME})
    # A corrupted HDF5 file that loops libhdf5 costs the probe's limit per open (h5/h5.cc,
    # 5 s by default): one second is plenty for the seeds, and keeps the replay in seconds.
    set_tests_properties(Fuzz.${NAME} PROPERTIES LABELS fuzz TIMEOUT 60
                         ENVIRONMENT "IDVO_HDF5_PROBE_MS=1000")
  endif()
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE idvo_build_settings ${ARG_LINK_LIBS})
  list(APPEND IDVO_FUZZ_TARGETS ${target})
  set(IDVO_FUZZ_TARGETS ${IDVO_FUZZ_TARGETS} PARENT_SCOPE)
endfunction()

set(IDVO_FUZZ_TARGETS "")
idvo_add_fuzz_target(trajectory LINK_LIBS idvo::evaluate idvo::ingest)
idvo_add_fuzz_target(snippets LINK_LIBS idvo::evaluate)
idvo_add_fuzz_target(times LINK_LIBS idvo::evaluate idvo::ingest)
idvo_add_fuzz_target(relative_pose LINK_LIBS idvo::evaluate)
idvo_add_fuzz_target(extrinsic LINK_LIBS idvo::evaluate)
idvo_add_fuzz_target(npy LINK_LIBS idvo::evaluate_depth)
# cli::ReadManifestFile is built from its source, without the rest of the CLI (idvo::cli links
# every command and the report).
idvo_add_fuzz_target(manifest_json SRCS ${PROJECT_SOURCE_DIR}/cli/manifest_file.cc
                     LINK_LIBS idvo::evaluate toml11::toml11)
idvo_add_fuzz_target(manifest_toml SRCS ${PROJECT_SOURCE_DIR}/cli/manifest_file.cc
                     LINK_LIBS idvo::evaluate toml11::toml11)
idvo_add_fuzz_target(calib_raw LINK_LIBS idvo::ingest)
idvo_add_fuzz_target(calib_odometry LINK_LIBS idvo::ingest)
idvo_add_fuzz_target(oxts LINK_LIBS idvo::ingest)
idvo_add_fuzz_target(timestamps LINK_LIBS idvo::ingest)
idvo_add_fuzz_target(velodyne LINK_LIBS idvo::ingest idvo::evaluate_depth)
idvo_add_fuzz_target(split_lists LINK_LIBS idvo::ingest idvo::dataset)
idvo_add_fuzz_target(png LINK_LIBS idvo::image idvo::evaluate_depth)
idvo_add_fuzz_target(json LINK_LIBS idvo::common idvo::schemas)
idvo_add_fuzz_target(cli_config LINK_LIBS idvo::cli)
idvo_add_fuzz_target(store LINK_LIBS idvo::dataset)
idvo_add_fuzz_target(store_validate LINK_LIBS idvo::dataset)
idvo_add_fuzz_target(depth_gt LINK_LIBS idvo::evaluate_depth)
idvo_add_fuzz_target(depth_pred LINK_LIBS idvo::evaluate_depth)
if(IDVO_WITH_TORCH AND IDVO_FUZZ_CHECKPOINT AND TARGET idvo::model)
  idvo_add_fuzz_target(checkpoint LINK_LIBS idvo::model ${TORCH_LIBRARIES})
  # Writes checkpoint seeds (not built by default; scripts/fuzz.sh uses it for its corpus).
  add_executable(idvo_fuzz_checkpoint_seed EXCLUDE_FROM_ALL make_checkpoint_seed.cc)
  target_include_directories(idvo_fuzz_checkpoint_seed PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(idvo_fuzz_checkpoint_seed PRIVATE idvo_build_settings idvo::model
                        ${TORCH_LIBRARIES})
endif()

if(NOT IDVO_FUZZ AND IDVO_BUILD_CLI)
  # Writes the generated binary seeds of corpus/ (not built by default).
  add_executable(idvo_fuzz_make_seeds EXCLUDE_FROM_ALL make_seeds.cc)
  target_include_directories(idvo_fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(idvo_fuzz_make_seeds PRIVATE idvo_build_settings idvo::dataset
                        idvo::evaluate_depth idvo::h5 idvo::image)
endif()

# `ninja idvo_fuzz` builds every target of this folder (and only those).
add_custom_target(idvo_fuzz DEPENDS ${IDVO_FUZZ_TARGETS})
