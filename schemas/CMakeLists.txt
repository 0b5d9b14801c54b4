# Each schema is embedded as a C string (schemas/schemas.h) and also installed as a file.
set(schema_sources)
foreach(pair "pose_metrics;kPoseMetrics" "snippet_store;kSnippetStore" "depth_metrics;kDepthMetrics" "pose_batch;kPoseBatch")
  list(GET pair 0 stem)
  list(GET pair 1 symbol)
  set(json ${CMAKE_CURRENT_SOURCE_DIR}/${stem}.schema.json)
  set(out ${PROJECT_BINARY_DIR}/generated/schemas/${stem}_schema.cc)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DSCHEMA=${json} -DOUTPUT=${out} -DNAME=${symbol}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
    DEPENDS ${json} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
    COMMENT "Embedding ${stem}.schema.json")
  list(APPEND schema_sources ${out})
endforeach()
idvo_add_library(schemas SRCS ${schema_sources})
install(FILES pose_metrics.schema.json snippet_store.schema.json depth_metrics.schema.json pose_batch.schema.json DESTINATION share/idvo/schemas COMPONENT evaluate)
