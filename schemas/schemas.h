#pragma once

// The JSON Schemas of schemas/*.schema.json, embedded in the binary so that installed tools
// validate without the source tree.
namespace idvo::schemas {

// schemas/pose_metrics.schema.json: the document `idvo evaluate pose --json` writes.
extern const char* const kPoseMetrics;
// schemas/snippet_store.schema.json: the HDF5 training store (checked on its description).
extern const char* const kSnippetStore;
// schemas/depth_metrics.schema.json: the document `idvo evaluate depth --json` writes.
extern const char* const kDepthMetrics;
// schemas/pose_batch.schema.json: the document `idvo evaluate batch --json` writes.
extern const char* const kPoseBatch;

}  // namespace idvo::schemas
