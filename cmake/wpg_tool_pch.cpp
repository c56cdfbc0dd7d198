// The owner of the tools' precompiled header (target wpg_tool_pch, CMakeLists.txt): CMake builds
// the header with this file's flags, and every wpg_add_tool reuses it. Nothing to compile.
