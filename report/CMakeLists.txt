# `idvo report`: the HTML page and its plots (no LibTorch). SVG is written here in C++;
# librsvg turns the same SVG into the PNGs of --png-dir.
idvo_add_library(report
  SRCS csv_table.cc depth_images.cc figures.cc inputs.cc plot.cc raster.cc report.cc
  PUBLIC_LINK_LIBS idvo::common idvo::evaluate idvo::evaluate_depth nlohmann_json::nlohmann_json
  PRIVATE_LINK_LIBS idvo::schemas idvo::ingest PkgConfig::RSVG idvo::image opencv_imgproc
  PCH <nlohmann/json.hpp> <string> <vector>)
