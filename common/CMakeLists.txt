configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/common/version.h @ONLY)

idvo_add_library(common
  SRCS child_process.cc worker_launcher.cc error.cc file_io.cc geometry.cc heap.cc json_schema.cc log.cc pose_text.cc progress.cc text_parse.cc
  PUBLIC_LINK_LIBS Eigen3::Eigen nlohmann_json::nlohmann_json
  PCH <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp> <string> <vector>)
