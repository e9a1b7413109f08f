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

void writeDoubles(hid_t group, const char* name, const std::vector<double>& v, hsize_t rows, hsize_t cols) {
  const hsize_t dims[2] = {rows, cols};
  writeDataset(group, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, cols == 1 ? 1 : 2, dims, v.data());
}

// Rows of a Vec3 column, for the particles in `sel` (all when null).
std::vector<double> rows3(std::span<const Vec3> col, const std::vector<std::size_t>* sel) {
  const std::size_t n = sel ? sel->size() : col.size();
  std::vector<double> buf(3 * n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3& x = col[sel ? (*sel)[k] : k];
    for (int a = 0; a < 3; ++a) buf[3 * k + a] = x[a];
  }
  return buf;
}

template <class T>
std::vector<T> pick(std::span<const T> col, const std::vector<std::size_t>& sel) {
  std::vector<T> out(sel.size());
  for (std::size_t k = 0; k < sel.size(); ++k) out[k] = col[sel[k]];
  return out;
}

// The point datasets of the spheres: every particle (sel null) in a scene without polyhedra.
void writeSpheres(hid_t group, const ParticleStore& p, const SnapshotPose& pose, const std::vector<std::size_t>* sel) {
  const std::size_t n = sel ? sel->size() : p.size();
  const hsize_t dims3[2] = {n, 3};
  const hsize_t dims1[1] = {n};
  writeDataset(group, "position_m", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, 2, dims3, rows3(pose.position_m, sel).data());
  writeDataset(group, "velocity_m_s", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, 2, dims3, rows3(pose.velocity_m_s, sel).data());
  if (!sel) {
    writeDataset(group, "radius_m", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, 1, dims1, p.radius().data());
    writeDataset(group, "generation", H5T_NATIVE_INT, H5T_STD_I32LE, 1, dims1, p.generation().data());
    writeDataset(group, "id", H5T_NATIVE_UINT64, H5T_STD_U64LE, 1, dims1, p.id().data());
    return;
  }
  writeDataset(group, "radius_m", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, 1, dims1, pick(p.radius(), *sel).data());
  writeDataset(group, "generation", H5T_NATIVE_INT, H5T_STD_I32LE, 1, dims1, pick(p.generation(), *sel).data());
  writeDataset(group, "id", H5T_NATIVE_UINT64, H5T_STD_U64LE, 1, dims1, pick(p.id(), *sel).data());
}

// The polyhedra of a frame as one XDMF Mixed mesh at their current pose: world vertices (each
// body's own, so no vertex is shared between bodies) and the topology stream, per body
// [16 (XDMF's Polyhedron cell code), face count, then per face: vertex count, vertex indices],
// faces counter-clockwise seen from outside (the order VTK's polyhedron cells expect). Mixed, not
// TopologyType="Polyhedron": ParaView 5.11's XDMF3 reader reads the latter as zero cells
// (docs/POLYHEDRA.md §12).
constexpr std::int64_t kXdmfPolyhedronCode = 16;

struct PolyhedronMesh {
  std::vector<double> vertices_m;
  std::vector<std::int64_t> topology;
  std::size_t vertexCount() const { return vertices_m.size() / 3; }
};

PolyhedronMesh polyhedronMesh(const ParticleStore& p, const SnapshotPose& pose, const std::vector<std::size_t>& bodies) {
  PolyhedronMesh m;
  for (const std::size_t i : bodies) {
    const shape::ConvexPolyhedron& s = p.polyhedron(i);
    const auto base = static_cast<std::int64_t>(m.vertexCount());
    const Eigen::Matrix3d rot = pose.orientation[i].toRotationMatrix();
    for (const Vec3& v : s.vertices()) {
      const Vec3 x = pose.position_m[i] + rot * v;
      m.vertices_m.insert(m.vertices_m.end(), {x.x(), x.y(), x.z()});
    }
    m.topology.push_back(kXdmfPolyhedronCode);
    m.topology.push_back(static_cast<std::int64_t>(s.faceCount()));
    for (std::size_t f = 0; f < s.faceCount(); ++f) {
      const auto loop = s.face(f);
      m.topology.push_back(static_cast<std::int64_t>(loop.size()));
      for (const int v : loop) m.topology.push_back(base + v);
    }
  }
  return m;
}

// Subgroup `polyhedra`: per body id, generation, mass_kg, volume_m3, position_m (centroid),
// velocity_m_s, orientation_wxyz (body -> world); the mesh: vertices_m, topology.
PolyhedronMesh writePolyhedra(hid_t frame, const ParticleStore& p, const SnapshotPose& pose,
                              const std::vector<std::size_t>& bodies) {
  H5Handle group{H5Gcreate2(frame, "polyhedra", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
  check(group.id, "create polyhedra group");
  const std::size_t n = bodies.size();
  const hsize_t dims1[1] = {n};
  writeDataset(group.id, "id", H5T_NATIVE_UINT64, H5T_STD_U64LE, 1, dims1, pick(p.id(), bodies).data());
  writeDataset(group.id, "generation", H5T_NATIVE_INT, H5T_STD_I32LE, 1, dims1, pick(p.generation(), bodies).data());
  writeDoubles(group.id, "mass_kg", pick(p.mass(), bodies), n, 1);
  std::vector<double> volume(n), quat(4 * n);
  for (std::size_t k = 0; k < n; ++k) {
    volume[k] = p.polyhedron(bodies[k]).volume_m3();
    const Quat& q = pose.orientation[bodies[k]];
    quat[4 * k] = q.w();
    quat[4 * k + 1] = q.x();
    quat[4 * k + 2] = q.y();
    quat[4 * k + 3] = q.z();
  }
  writeDoubles(group.id, "volume_m3", volume, n, 1);
  writeDoubles(group.id, "position_m", rows3(pose.position_m, &bodies), n, 3);
  writeDoubles(group.id, "velocity_m_s", rows3(pose.velocity_m_s, &bodies), n, 3);
  writeDoubles(group.id, "orientation_wxyz", quat, n, 4);
  PolyhedronMesh mesh = polyhedronMesh(p, pose, bodies);
  writeDoubles(group.id, "vertices_m", mesh.vertices_m, mesh.vertexCount(), 3);
  const hsize_t dims_t[1] = {mesh.topology.size()};
  writeDataset(group.id, "topology", H5T_NATIVE_INT64, H5T_STD_I64LE, 1, dims_t, mesh.topology.data());
  return mesh;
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
  write(p, SnapshotPose{p.position(), p.velocity(), p.orientation()}, time_s);
}

void SnapshotWriter::write(const ParticleStore& p, const SnapshotPose& pose, double time_s) {
  if (pose.position_m.size() != p.size() || pose.velocity_m_s.size() != p.size() ||
      (p.hasPolyhedra() && pose.orientation.size() != p.size()))
    throw std::invalid_argument("snapshot pose does not match the particle store");
  if (file_ < 0) throw std::runtime_error("snapshot file already closed");
  // The final state of a run that ended on a snapshot time is that snapshot: a second frame at
  // the same time would show every body twice in ParaView.
  if (!frames_.empty() && frames_.back().time_s == time_s) return;
  const std::lock_guard lock(hdf5Mutex());
  char name[32];
  std::snprintf(name, sizeof name, "step_%06zu", frames_.size());
  H5Handle group{H5Gcreate2(static_cast<hid_t>(file_), name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
  check(group.id, "create snapshot group");
  Frame frame{name, time_s, p.size(), std::nullopt};
  if (!p.hasPolyhedra()) {
    writeSpheres(group.id, p, pose, nullptr);  // what a sphere-only scene has always written
  } else {
    std::vector<std::size_t> spheres, bodies;
    for (std::size_t i = 0; i < p.size(); ++i) (p.isPolyhedron(i) ? bodies : spheres).push_back(i);
    writeSpheres(group.id, p, pose, &spheres);
    const PolyhedronMesh mesh = writePolyhedra(group.id, p, pose, bodies);
    frame.n = spheres.size();
    frame.polyhedra = Frame::Polyhedra{bodies.size(), mesh.vertexCount(), mesh.topology.size()};
  }
  H5Handle aspace{H5Screate(H5S_SCALAR), H5Sclose};
  H5Handle attr{H5Acreate2(group.id, "time_s", H5T_IEEE_F64LE, aspace.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  check(attr.id, "create time attribute");
  H5Awrite(attr.id, H5T_NATIVE_DOUBLE, &time_s);
  frames_.push_back(std::move(frame));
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
  auto item = [&](const std::string& path, const std::string& dims, const char* type, int prec) {
    out << "<DataItem Dimensions=\"" << dims << "\" NumberType=\"" << type << "\" Precision=\"" << prec << "\" Format=\"HDF\">"
        << h5 << ":/" << path << "</DataItem>";
  };
  auto spheres = [&](const Frame& f, const std::string& name) {
    const std::string n = std::to_string(f.n), n3 = n + " 3", g = f.group + "/";
    out << "<Grid Name=\"" << name << "\" GridType=\"Uniform\">\n";
    if (!f.polyhedra) out << "<Time Value=\"" << f.time_s << "\"/>\n";
    out << "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"/>\n"
        << "<Geometry GeometryType=\"XYZ\">";
    item(g + "position_m", n3, "Float", 8);
    out << "</Geometry>\n<Attribute Name=\"radius_m\" AttributeType=\"Scalar\" Center=\"Node\">";
    item(g + "radius_m", n, "Float", 8);
    out << "</Attribute>\n<Attribute Name=\"velocity_m_s\" AttributeType=\"Vector\" Center=\"Node\">";
    item(g + "velocity_m_s", n3, "Float", 8);
    out << "</Attribute>\n<Attribute Name=\"generation\" AttributeType=\"Scalar\" Center=\"Node\">";
    item(g + "generation", n, "Int", 4);
    out << "</Attribute>\n</Grid>\n";
  };
  // One cell per body; its attributes are cell data (docs/POLYHEDRA.md §12).
  auto polyhedra = [&](const Frame& f) {
    const Frame::Polyhedra& ph = *f.polyhedra;
    const std::string n = std::to_string(ph.bodies), g = f.group + "/polyhedra/";
    out << "<Grid Name=\"polyhedra\" GridType=\"Uniform\">\n<Topology TopologyType=\"Mixed\" NumberOfElements=\"" << n << "\">";
    item(g + "topology", std::to_string(ph.topology), "Int", 8);
    out << "</Topology>\n<Geometry GeometryType=\"XYZ\">";
    item(g + "vertices_m", std::to_string(ph.vertices) + " 3", "Float", 8);
    out << "</Geometry>\n";
    auto cell = [&](const char* set, const char* kind, const std::string& dims, const char* type, int prec) {
      out << "<Attribute Name=\"" << set << "\" AttributeType=\"" << kind << "\" Center=\"Cell\">";
      item(g + set, dims, type, prec);
      out << "</Attribute>\n";
    };
    cell("id", "Scalar", n, "UInt", 8);
    cell("mass_kg", "Scalar", n, "Float", 8);
    cell("volume_m3", "Scalar", n, "Float", 8);
    cell("generation", "Scalar", n, "Int", 4);
    cell("velocity_m_s", "Vector", n + " 3", "Float", 8);
    out << "</Grid>\n";
  };
  for (const Frame& f : frames_) {
    if (!f.polyhedra) {
      spheres(f, f.group);
      continue;
    }
    // A scene with polyhedra: per time a spatial collection of the spheres (points) and the
    // polyhedra (cells); an empty part is left out, so a reader never meets a zero-sized mesh.
    out << "<Grid Name=\"" << f.group << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n<Time Value=\"" << f.time_s
        << "\"/>\n";
    if (f.n > 0 || f.polyhedra->bodies == 0) spheres(f, "spheres");
    if (f.polyhedra->bodies > 0) polyhedra(f);
    out << "</Grid>\n";
  }
  out << "</Grid>\n</Domain>\n</Xdmf>\n";
}

}  // namespace rocksweep::engine
