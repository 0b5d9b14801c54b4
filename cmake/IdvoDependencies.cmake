# Every dependency comes from Debian's packages (scripts/install-deps.sh) and is found here.
include_guard(GLOBAL)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
if(IDVO_BUILD_CLI)
  find_package(CLI11 2.1 REQUIRED)
  find_package(toml11 3.7 REQUIRED)  # batch manifests in TOML (cli/manifest_file.cc)
endif()
if(IDVO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(IDVO_BUILD_BENCH)
  find_package(benchmark QUIET)
endif()
# The data stages (ingest/flow/synth/dataset) need these and the CLI links every stage; the
# evaluate library alone (IDVO_BUILD_CLI=OFF) needs only Eigen and nlohmann_json.
if(IDVO_BUILD_CLI)
  find_package(TBB REQUIRED)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs video)
  find_package(HDF5 REQUIRED COMPONENTS C)
  find_package(PNG REQUIRED)
  find_package(JPEG REQUIRED)
  # The report's PNG output: librsvg draws the same SVG the page shows.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(RSVG REQUIRED IMPORTED_TARGET librsvg-2.0 cairo)
endif()
if(IDVO_WITH_TORCH)
  find_package(Torch REQUIRED)
  # Data-parallel training (model/distributed.cc) uses LibTorch's c10d: ProcessGroupGloo's
  # header includes Gloo's (Debian: libgloo-dev), NCCL's needs nccl.h and a CUDA LibTorch.
  find_path(IDVO_GLOO_INCLUDE_DIR gloo/config.h)
  if(NOT IDVO_GLOO_INCLUDE_DIR)
    message(FATAL_ERROR "idvo: Gloo's headers (gloo/config.h) are missing: apt install libgloo-dev")
  endif()
  find_path(IDVO_NCCL_INCLUDE_DIR nccl.h)
  set(IDVO_C10D_NCCL OFF)
  if(TARGET torch_cuda AND IDVO_NCCL_INCLUDE_DIR)
    set(IDVO_C10D_NCCL ON)
  endif()
endif()

message(STATUS "idvo: Eigen ${Eigen3_VERSION}, TBB ${TBB_VERSION}, OpenCV ${OpenCV_VERSION}, "
               "HDF5 ${HDF5_VERSION}, LibTorch ${Torch_VERSION} (IDVO_WITH_TORCH=${IDVO_WITH_TORCH}, "
               "NCCL ${IDVO_C10D_NCCL})")
