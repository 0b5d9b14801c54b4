# The HDF5 training store: prepare (sources -> resized, static-free shots), the reader, the
# shot-level sampler with augmentation.
idvo_add_library(dataset
  SRCS store.cc prepare.cc sampler.cc leakage.cc
  PUBLIC_LINK_LIBS idvo::ingest idvo::flow idvo::h5 opencv_core nlohmann_json::nlohmann_json
  PRIVATE_LINK_LIBS idvo::schemas idvo::evaluate_depth TBB::tbb idvo::image opencv_imgproc
  PCH <Eigen/Core> <opencv2/core.hpp> <nlohmann/json.hpp> <string> <vector>)
