#include <rocksweep/engine/snapshot_writer.hpp>

#include <cstdio>
#include <fstream>
#include <mutex>
#include <stdexcept>

#include <hdf5.h>

namespace rocksweep::engine {

namespace {

// Closes an HDF5 handle on scope exit.
struct H5Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~H5Handle() {
    if (id >= 0) close(id);
  }
};

// Debian's HDF5 is not built thread-safe, and a sweep runs jobs on several threads: every HDF5
// call of the process goes through this lock. HDF5's own error stack is silenced; our exceptions
// name what failed.
std::mutex& hdf5Mutex() {
  static std::mutex m;
  return m;
}

void silenceHdf5() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

void check(hid_t id, const char* what) {
  if (id < 0) throw std::runtime_error(std::string("HDF5: cannot ") + what);
}

void writeDataset(hid_t group, const char* name, hid_t mem_type, hid_t file_type, int rank, const hsize_t* dims,
                  const void* data) {
  H5Handle space{H5Screate_simple(rank, dims, nullptr), H5Sclose};
  check(space.id, "create dataspace");
  H5Handle set{H5Dcreate2(group, name, file_type, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose};
  check(set.id, "create dataset");
  if (dims[0] > 0 && H5Dwrite(set.id, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    throw std::runtime_error(std::string("HDF5: cannot write ") + name);
  }
}

}  // namespace

SnapshotWriter::SnapshotWriter(std::filesystem::path h5_path) : path_(std::move(h5_path)) {
  if (path_.has_parent_path()) std::filesystem::create_directories(path_.parent_path());
  const std::lock_guard lock(hdf5Mutex());
  silenceHdf5();
  file_ = H5Fcreate(path_.string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw std::runtime_error("cannot create snapshot file " + path_.string());
}

SnapshotWriter::~SnapshotWriter() {
  try {
    finish();
  } catch (...) {
    // Destructors must not throw; finish() is called explicitly on the normal path.
  }
}

void SnapshotWriter::write(const ParticleStore& p, double time_s) {
  if (file_ < 0) throw std::runtime_error("snapshot file already closed");
  const std::lock_guard lock(hdf5Mutex());
  char name[32];
  std::snprintf(name, sizeof name, "step_%06zu", frames_.size());
  H5Handle group{H5Gcreate2(static_cast<hid_t>(file_), name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
  check(group.id, "create snapshot group");
  const std::size_t n = p.size();
  std::vector<double> buf(3 * n);
  const hsize_t dims3[2] = {n, 3};
  const hsize_t dims1[1] = {n};
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) buf[3 * i + a] = p.position()[i][a];
  writeDataset(group.id, "position_m", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, 2, dims3, buf.data());
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) buf[3 * i + a] = p.velocity()[i][a];
  writeDataset(group.id, "velocity_m_s", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, 2, dims3, buf.data());
  writeDataset(group.id, "radius_m", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, 1, dims1, p.radius().data());
  writeDataset(group.id, "generation", H5T_NATIVE_INT, H5T_STD_I32LE, 1, dims1, p.generation().data());
  writeDataset(group.id, "id", H5T_NATIVE_UINT64, H5T_STD_U64LE, 1, dims1, p.id().data());
  H5Handle aspace{H5Screate(H5S_SCALAR), H5Sclose};
  H5Handle attr{H5Acreate2(group.id, "time_s", H5T_IEEE_F64LE, aspace.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  check(attr.id, "create time attribute");
  H5Awrite(attr.id, H5T_NATIVE_DOUBLE, &time_s);
  frames_.push_back({name, time_s, n});
}

std::filesystem::path SnapshotWriter::xdmfPath() const {
  auto x = path_;
  x.replace_extension(".xdmf");
  return x;
}

void SnapshotWriter::finish() {
  if (file_ < 0) return;
  {
    const std::lock_guard lock(hdf5Mutex());
    H5Fclose(static_cast<hid_t>(file_));
  }
  file_ = -1;
  std::ofstream out(xdmfPath());
  if (!out) throw std::runtime_error("cannot write " + xdmfPath().string());
  const std::string h5 = path_.filename().string();  // relative: the pair can be moved together
  out << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
      << "<Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  auto item = [&](const Frame& f, const char* set, const char* dims, const char* type, int prec) {
    out << "<DataItem Dimensions=\"" << dims << "\" NumberType=\"" << type << "\" Precision=\"" << prec << "\" Format=\"HDF\">"
        << h5 << ":/" << f.group << "/" << set << "</DataItem>";
  };
  for (const Frame& f : frames_) {
    const std::string n = std::to_string(f.n), n3 = n + " 3";
    out << "<Grid Name=\"" << f.group << "\" GridType=\"Uniform\">\n<Time Value=\"" << f.time_s << "\"/>\n"
        << "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"/>\n"
        << "<Geometry GeometryType=\"XYZ\">";
    item(f, "position_m", n3.c_str(), "Float", 8);
    out << "</Geometry>\n<Attribute Name=\"radius_m\" AttributeType=\"Scalar\" Center=\"Node\">";
    item(f, "radius_m", n.c_str(), "Float", 8);
    out << "</Attribute>\n<Attribute Name=\"velocity_m_s\" AttributeType=\"Vector\" Center=\"Node\">";
    item(f, "velocity_m_s", n3.c_str(), "Float", 8);
    out << "</Attribute>\n<Attribute Name=\"generation\" AttributeType=\"Scalar\" Center=\"Node\">";
    item(f, "generation", n.c_str(), "Int", 4);
    out << "</Attribute>\n</Grid>\n";
  }
  out << "</Grid>\n</Domain>\n</Xdmf>\n";
}

}  // namespace rocksweep::engine
