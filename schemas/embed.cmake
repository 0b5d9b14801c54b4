# Turns a JSON Schema file into a C++ source defining `const char* <NAME>` (cmake -P).
# Inputs: SCHEMA (the .json), OUTPUT (the .cc), NAME (the symbol).
file(READ "${SCHEMA}" content)
file(WRITE "${OUTPUT}.tmp"
  "// Generated from ${SCHEMA}; do not edit.\n"
  "namespace idvo::schemas {\n"
  "extern const char* const ${NAME};\n"
  "const char* const ${NAME} = R\"idvo_schema(${content})idvo_schema\";\n"
  "}  // namespace idvo::schemas\n")
file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
