#pragma once
#include <cstddef>
#include <filesystem>

namespace rocksweep::sweep {

// Writes every done job of the store to an HDF5 file (HDF5 C API), one table per quantity, rows
// in sweep order; layout documented in sweep/STORE.md ("HDF5 export"). Variable-length lists
// (PSD, fragments) are stored flat with an `offsets` array (CSR): the rows of job i are
// offsets[i] .. offsets[i+1]-1. Returns the number of jobs written. Reads the store read-only.
std::size_t exportHdf5(const std::filesystem::path& store_path, const std::filesystem::path& out_path);

}  // namespace rocksweep::sweep
