# idvo.store (pure Python on h5py) against the C++ reader and sampler: included from
# tests/python/CMakeLists.txt. idvo_sampler_dump prints what dataset::SnippetStore and
# dataset::ShotSampler (augmentation disabled) see in a store, as JSON lines; test_store.py makes
# small stores with `idvo synth` + `idvo prepare` and compares idvo.store with it (frame bytes,
# intrinsics, timestamps, poses, depth, windows) for several sampler configurations (~10 s).
add_executable(idvo_sampler_dump ${CMAKE_CURRENT_LIST_DIR}/sampler_dump.cc)
target_link_libraries(idvo_sampler_dump PRIVATE idvo_build_settings idvo::dataset)

idvo_add_pytest(store test_store.py ENVIRONMENT IDVO_SAMPLER_DUMP=$<TARGET_FILE:idvo_sampler_dump>)
