# RAII wrappers over the HDF5 C API (the training store, depth caches and predictions).
idvo_add_library(h5
  SRCS h5.cc
  PUBLIC_LINK_LIBS idvo::common HDF5::HDF5)
