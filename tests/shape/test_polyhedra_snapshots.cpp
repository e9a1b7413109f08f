// Snapshots of polyhedra (issue 14 item 5, docs/POLYHEDRA.md §12): HDF5 datasets read back with
// the HDF5 C API, the XDMF checked as XML and against the datasets it names.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <rocksweep/engine/particle_store.hpp>
#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/simulation.hpp>
#include <rocksweep/engine/snapshot_writer.hpp>

#include "support/scenes.hpp"
#include "support/temp_dir.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::testing;
using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

// Read-only view of a snapshot file.
class H5File {
 public:
  explicit H5File(const std::filesystem::path& p) : id_(H5Fopen(p.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {}
  ~H5File() {
    if (id_ >= 0) H5Fclose(id_);
  }
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;
  bool ok() const { return id_ >= 0; }

  bool exists(const std::string& path) const {
    // Each link on the way must exist before the next is asked for.
    std::string sofar;
    std::istringstream in(path);
    for (std::string part; std::getline(in, part, '/');) {
      if (part.empty()) continue;
      sofar += "/" + part;
      if (H5Lexists(id_, sofar.c_str(), H5P_DEFAULT) <= 0) return false;
    }
    return !sofar.empty();
  }
  std::vector<hsize_t> dims(const std::string& path) const {
    const hid_t set = H5Dopen2(id_, path.c_str(), H5P_DEFAULT);
    if (set < 0) return {};
    const hid_t space = H5Dget_space(set);
    std::vector<hsize_t> d(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, d.data(), nullptr);
    H5Sclose(space);
    H5Dclose(set);
    return d;
  }
  template <class T>
  std::vector<T> read(const std::string& path, hid_t mem_type) const {
    std::size_t n = 1;
    for (const hsize_t d : dims(path)) n *= d;
    std::vector<T> v(n);
    const hid_t set = H5Dopen2(id_, path.c_str(), H5P_DEFAULT);
    EXPECT_GE(set, 0) << path;
    if (set < 0) return {};
    if (n > 0) {
      EXPECT_GE(H5Dread(set, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << path;
    }
    H5Dclose(set);
    return v;
  }
  std::vector<double> doubles(const std::string& p) const { return read<double>(p, H5T_NATIVE_DOUBLE); }
  std::vector<std::int64_t> int64s(const std::string& p) const { return read<std::int64_t>(p, H5T_NATIVE_INT64); }
  std::vector<std::uint64_t> ids(const std::string& p) const { return read<std::uint64_t>(p, H5T_NATIVE_UINT64); }
  std::set<std::string> members(const std::string& group) const {
    std::set<std::string> names;
    H5Literate_by_name(
        id_, group.c_str(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
        [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
          static_cast<std::set<std::string>*>(out)->insert(name);
          return 0;
        },
        &names, H5P_DEFAULT);
    return names;
  }

 private:
  hid_t id_;
};

// One element of the XDMF file as a small well-formedness check sees it.
struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;
};

// Parses `xml` (no comments or CDATA: the writer emits none); every start tag must be closed by
// the matching end tag and there must be one root. Fails the test otherwise.
std::vector<XmlElement> parseXml(const std::string& xml) {
  std::vector<XmlElement> out;
  std::vector<std::size_t> open;  // indices into out
  std::size_t roots = 0, pos = 0;
  const std::regex attr(R"re(([A-Za-z_][\w.-]*)\s*=\s*"([^"]*)")re");
  while ((pos = xml.find('<', pos)) != std::string::npos) {
    const std::size_t end = xml.find('>', pos);
    if (end == std::string::npos) {
      ADD_FAILURE() << "unterminated tag at " << pos;
      return out;
    }
    const std::string tag = xml.substr(pos + 1, end - pos - 1);
    const std::size_t text_start = end + 1;
    if (!tag.empty() && (tag[0] == '?' || tag[0] == '!')) {  // declaration, DOCTYPE
      pos = text_start;
      continue;
    }
    if (!tag.empty() && tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (open.empty() || out[open.back()].name != name) {
        ADD_FAILURE() << "</" << name << "> closes " << (open.empty() ? std::string("nothing") : out[open.back()].name);
        return out;
      }
      open.pop_back();
      pos = text_start;
      continue;
    }
    const bool self_closing = !tag.empty() && tag.back() == '/';
    const std::string body = self_closing ? tag.substr(0, tag.size() - 1) : tag;
    XmlElement e;
    e.name = body.substr(0, body.find_first_of(" \t\n"));
    for (std::sregex_iterator it(body.begin(), body.end(), attr), stop; it != stop; ++it) e.attributes[(*it)[1]] = (*it)[2];
    if (open.empty()) ++roots;
    const std::size_t next = xml.find('<', text_start);
    e.text = xml.substr(text_start, next - text_start);
    out.push_back(std::move(e));
    if (!self_closing) open.push_back(out.size() - 1);
    pos = text_start;
  }
  EXPECT_TRUE(open.empty()) << open.size() << " elements left open";
  EXPECT_EQ(roots, 1u);
  return out;
}

std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<hsize_t> parseDims(const std::string& text) {
  std::vector<hsize_t> d;
  std::istringstream in(text);
  for (hsize_t v; in >> v;) d.push_back(v);
  return d;
}

// Every DataItem names an existing dataset of `h5` ("file.h5:/group/set") with the dimensions it
// states; returns the XML elements for further checks.
std::vector<XmlElement> checkXdmf(const std::filesystem::path& xdmf, const H5File& h5, const std::string& h5_name) {
  const std::vector<XmlElement> xml = parseXml(readText(xdmf));
  std::size_t items = 0;
  for (const XmlElement& e : xml) {
    if (e.name != "DataItem") continue;
    ++items;
    const std::string prefix = h5_name + ":";
    EXPECT_EQ(e.text.rfind(prefix, 0), 0u) << e.text;
    const std::string path = e.text.substr(prefix.size());
    EXPECT_TRUE(h5.exists(path)) << path;
    EXPECT_EQ(h5.dims(path), parseDims(e.attributes.at("Dimensions"))) << path;
  }
  EXPECT_GT(items, 0u);
  // xmllint (Debian libxml2-utils), where installed, checks the same file independently.
  if (std::system("command -v xmllint > /dev/null 2>&1") == 0) {
    EXPECT_EQ(std::system(("xmllint --noout '" + xdmf.string() + "'").c_str()), 0);
  }
  return xml;
}

ParticleInit sphere(const Vector3d& x, double r) {
  ParticleInit p;
  p.position_m = x;
  p.radius_m = r;
  p.mass_kg = 2930.0 * 4.0 / 3.0 * 3.14159 * r * r * r;
  return p;
}

ParticleInit body(const shape::ConvexPolyhedron& s, const Vector3d& x, const Quaterniond& q) {
  ParticleInit p;
  p.polyhedron = std::make_shared<const shape::ConvexPolyhedron>(s);
  p.position_m = x;
  p.orientation = q;
  p.mass_kg = 2930.0 * s.volume_m3();
  return p;
}

// Distance from `x` to the nearest row of an [n x 3] array.
double nearestRow(const std::vector<double>& rows, std::size_t first, std::size_t count, const Vector3d& x) {
  double best = 1e300;
  for (std::size_t k = first; k < first + count; ++k)
    best = std::min(best, (Vector3d(rows[3 * k], rows[3 * k + 1], rows[3 * k + 2]) - x).norm());
  return best;
}

}  // namespace

TEST(PolyhedraSnapshots, WriterPutsBoxAndTetrahedronAtTheirPose) {
  const rocksweep::testing::TempDir tmp;
  const Vector3d box_size(1.0, 2.0, 0.5), box_at(1.0, 2.0, 3.0);
  const Quaterniond box_q(Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()));
  const Quaterniond tet_q(Eigen::AngleAxisd(-1.1, Vector3d(0, 1, 1).normalized()));
  const auto tet = shape::ConvexPolyhedron::regularTetrahedron(0.8);
  ParticleStore store;
  store.append(sphere({-2, 0, 1}, 0.1));
  store.append(body(shape::ConvexPolyhedron::box(box_size), box_at, box_q));
  store.append(sphere({-2, 1, 1}, 0.2));
  store.append(body(tet, {4, 0, 2}, tet_q));
  store.append(sphere({-2, 2, 1}, 0.3));
  {
    SnapshotWriter w(tmp / "poly.h5");
    w.write(store, 0.25);
    w.finish();
  }
  const H5File h5(tmp / "poly.h5");
  ASSERT_TRUE(h5.ok());
  // The spheres, in store order, and nothing of the polyhedra among them.
  EXPECT_EQ(h5.dims("/step_000000/position_m"), (std::vector<hsize_t>{3, 3}));
  EXPECT_EQ(h5.ids("/step_000000/id"), (std::vector<std::uint64_t>{store.id()[0], store.id()[2], store.id()[4]}));
  EXPECT_EQ(h5.doubles("/step_000000/radius_m"), (std::vector<double>{0.1, 0.2, 0.3}));
  const std::string g = "/step_000000/polyhedra/";
  EXPECT_EQ(h5.ids(g + "id"), (std::vector<std::uint64_t>{store.id()[1], store.id()[3]}));
  const auto volume = h5.doubles(g + "volume_m3");
  ASSERT_EQ(volume.size(), 2u);
  EXPECT_NEAR(volume[0], 1.0, 1e-12);
  EXPECT_NEAR(volume[1], tet.volume_m3(), 1e-15);
  const auto mass = h5.doubles(g + "mass_kg");
  ASSERT_EQ(mass.size(), 2u);
  EXPECT_DOUBLE_EQ(mass[0], store.mass()[1]);
  EXPECT_DOUBLE_EQ(mass[1], store.mass()[3]);
  EXPECT_EQ(h5.dims(g + "orientation_wxyz"), (std::vector<hsize_t>{2, 4}));

  // Vertices: the box's corners from its input pose (8 rows), then the tetrahedron's (4 rows).
  ASSERT_EQ(h5.dims(g + "vertices_m"), (std::vector<hsize_t>{12, 3}));
  const auto vx = h5.doubles(g + "vertices_m");
  for (int c = 0; c < 8; ++c) {
    const Vector3d corner(c & 1 ? 0.5 : -0.5, c & 2 ? 0.5 : -0.5, c & 4 ? 0.5 : -0.5);
    EXPECT_LT(nearestRow(vx, 0, 8, box_at + box_q * corner.cwiseProduct(box_size)), 1e-12) << "corner " << c;
  }
  for (const Vector3d& v : tet.vertices()) EXPECT_LT(nearestRow(vx, 8, 4, Vector3d(4, 0, 2) + tet_q * v), 1e-12);

  // Topology (XDMF Mixed): per body the Polyhedron code 16, a face count, then per face its vertex
  // count and vertices, all of that body, wound counter-clockwise seen from outside (Newell normal
  // away from the centroid).
  const auto topo = h5.int64s(g + "topology");
  ASSERT_EQ(topo.size(), (2u + 6u * 5u) + (2u + 4u * 4u));
  const std::vector<Vector3d> centre{box_at, {4, 0, 2}};
  const std::size_t first[] = {0, 8, 12};
  std::size_t k = 0;
  for (int b = 0; b < 2; ++b) {
    EXPECT_EQ(topo[k++], 16) << "body " << b;
    const auto faces = topo[k++];
    EXPECT_EQ(faces, b == 0 ? 6 : 4);
    for (std::int64_t f = 0; f < faces; ++f) {
      const auto n = static_cast<std::size_t>(topo[k++]);
      ASSERT_GE(n, 3u);
      Vector3d newell = Vector3d::Zero(), mid = Vector3d::Zero();
      for (std::size_t j = 0; j < n; ++j) {
        const auto a = static_cast<std::size_t>(topo[k + j]), c = static_cast<std::size_t>(topo[k + (j + 1) % n]);
        ASSERT_GE(a, first[b]);
        ASSERT_LT(a, first[b + 1]);
        const Vector3d pa(vx[3 * a], vx[3 * a + 1], vx[3 * a + 2]), pc(vx[3 * c], vx[3 * c + 1], vx[3 * c + 2]);
        newell += pa.cross(pc);
        mid += pa / static_cast<double>(n);
      }
      EXPECT_GT(newell.dot(mid - centre[static_cast<std::size_t>(b)]), 0.0) << "body " << b << " face " << f;
      k += n;
    }
  }
  EXPECT_EQ(k, topo.size());

  // The XDMF: well formed, names those datasets, one Polyhedron cell per body in a Mixed topology.
  const auto xml = checkXdmf(tmp / "poly.xdmf", h5, "poly.h5");
  std::size_t polyhedron_topologies = 0, spatial = 0;
  std::set<std::string> cell_attributes;
  for (const XmlElement& e : xml) {
    if (e.name == "Topology" && e.attributes.at("TopologyType") == "Mixed") {
      ++polyhedron_topologies;
      EXPECT_EQ(e.attributes.at("NumberOfElements"), "2");
    }
    if (e.name == "Grid" && e.attributes.count("CollectionType") && e.attributes.at("CollectionType") == "Spatial") ++spatial;
    if (e.name == "Attribute" && e.attributes.at("Center") == "Cell") cell_attributes.insert(e.attributes.at("Name"));
    if (e.name == "Time") {
      EXPECT_EQ(e.attributes.at("Value"), "0.25");
    }
  }
  EXPECT_EQ(polyhedron_topologies, 1u);
  EXPECT_EQ(spatial, 1u);
  for (const char* a : {"id", "mass_kg", "volume_m3", "generation"}) EXPECT_EQ(cell_attributes.count(a), 1u) << a;
}

TEST(PolyhedraSnapshots, SphereOnlySnapshotIsUnchanged) {
  // The layout every sphere-only scene wrote before polyhedra: five datasets, a Polyvertex grid.
  const rocksweep::testing::TempDir tmp;
  ParticleStore store;
  store.append(sphere({0, 0, 1}, 0.1));
  store.append(sphere({1, 0, 1}, 0.2));
  {
    SnapshotWriter w(tmp / "s.h5");
    w.write(store, 0.5);
    w.finish();
  }
  const H5File h5(tmp / "s.h5");
  EXPECT_EQ(h5.members("/step_000000"), (std::set<std::string>{"generation", "id", "position_m", "radius_m", "velocity_m_s"}));
  EXPECT_EQ(h5.doubles("/step_000000/position_m"), (std::vector<double>{0, 0, 1, 1, 0, 1}));
  const std::string expected =
      "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
      "<Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n"
      "<Grid Name=\"step_000000\" GridType=\"Uniform\">\n<Time Value=\"0.5\"/>\n"
      "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"2\" NodesPerElement=\"1\"/>\n"
      "<Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"2 3\" NumberType=\"Float\" Precision=\"8\" "
      "Format=\"HDF\">s.h5:/step_000000/position_m</DataItem></Geometry>\n"
      "<Attribute Name=\"radius_m\" AttributeType=\"Scalar\" Center=\"Node\"><DataItem Dimensions=\"2\" "
      "NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">s.h5:/step_000000/radius_m</DataItem></Attribute>\n"
      "<Attribute Name=\"velocity_m_s\" AttributeType=\"Vector\" Center=\"Node\"><DataItem Dimensions=\"2 3\" "
      "NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">s.h5:/step_000000/velocity_m_s</DataItem></Attribute>\n"
      "<Attribute Name=\"generation\" AttributeType=\"Scalar\" Center=\"Node\"><DataItem Dimensions=\"2\" "
      "NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">s.h5:/step_000000/generation</DataItem></Attribute>\n"
      "</Grid>\n</Grid>\n</Domain>\n</Xdmf>\n";
  EXPECT_EQ(readText(tmp / "s.xdmf"), expected);
  checkXdmf(tmp / "s.xdmf", h5, "s.h5");
}

TEST(PolyhedraSnapshots, SceneWithBoxAndSpheresWritesEveryFrameAtThePose) {
  const rocksweep::testing::TempDir tmp;
  const Quaterniond q(Eigen::AngleAxisd(0.3, Vector3d(1, 1, 0).normalized()));
  nlohmann::json particles = nlohmann::json::array({boxParticle({0.4, 0.3, 0.2}, {0, 0, 0.6}, q)});
  for (int k = 0; k < 3; ++k) particles.push_back({{"position_m", {1.0 + 0.5 * k, 0.0, 0.3 + 0.2 * k}}, {"radius_m", 0.1}});
  nlohmann::json scene = polyScene(particles, 0.05);
  scene["output"] = {{"snapshots", {{"path", (tmp / "scene.h5").string()}, {"every_s", 0.01}}}};
  Simulation sim(parseScene(scene));
  sim.run();
  ASSERT_FALSE(sim.failed()) << sim.failure();
  const ParticleStore& p = sim.particles();
  ASSERT_EQ(p.size(), 4u);

  const H5File h5(tmp / "scene.h5");
  ASSERT_TRUE(h5.ok());
  const std::set<std::string> frames = h5.members("/");
  ASSERT_GE(frames.size(), 6u);  // t = 0, every 0.01 s, the end
  for (const std::string& f : frames) {
    EXPECT_EQ(h5.dims("/" + f + "/position_m"), (std::vector<hsize_t>{3, 3})) << f;
    EXPECT_EQ(h5.dims("/" + f + "/polyhedra/vertices_m"), (std::vector<hsize_t>{8, 3})) << f;
    EXPECT_EQ(h5.dims("/" + f + "/polyhedra/topology"), (std::vector<hsize_t>{32})) << f;
  }
  // The last frame is the final state: the box's vertices where the store puts them.
  const std::string last = "/" + *frames.rbegin() + "/polyhedra/";
  const auto vx = h5.doubles(last + "vertices_m");
  std::size_t box = 0;
  while (!p.isPolyhedron(box)) ++box;
  EXPECT_EQ(h5.ids(last + "id"), (std::vector<std::uint64_t>{p.id()[box]}));
  EXPECT_DOUBLE_EQ(h5.doubles(last + "mass_kg").at(0), p.mass()[box]);
  const auto& s = p.polyhedron(box);
  for (std::size_t v = 0; v < s.vertices().size(); ++v) {
    const Vector3d x = p.position()[box] + p.orientation()[box] * s.vertices()[v];
    EXPECT_LT((Vector3d(vx[3 * v], vx[3 * v + 1], vx[3 * v + 2]) - x).norm(), 1e-12) << v;
  }
  // It has moved since the first frame (the check above is not of the input pose again).
  const auto v0 = h5.doubles("/" + *frames.begin() + "/polyhedra/vertices_m");
  EXPECT_GT(std::abs(v0[2] - vx[2]), 1e-4);
  const auto xml = checkXdmf(tmp / "scene.xdmf", h5, "scene.h5");
  EXPECT_EQ(std::count_if(xml.begin(), xml.end(), [](const XmlElement& e) { return e.name == "Time"; }),
            static_cast<std::ptrdiff_t>(frames.size()));
}
