#pragma once
// The git commit this binary was built from (cmake/source_commit.cmake): "<sha>", "<sha>+dirty"
// when tracked files differed from it at build time, or "unknown" when built outside git.
namespace rocksweep::cli {
const char* sourceCommit();
}  // namespace rocksweep::cli
