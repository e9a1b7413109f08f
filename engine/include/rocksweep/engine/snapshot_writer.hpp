#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

// Particle snapshots as HDF5 (one group per snapshot: position_m [N x 3], velocity_m_s [N x 3],
// radius_m [N], generation [N], id [N]; attribute time_s) plus an XDMF file beside it (same stem,
// .xdmf) that ParaView opens directly as a temporal point collection. Written only when a scene
// asks for `output.snapshots`. Throws std::runtime_error on I/O failure.
// Once the store has held a polyhedron, those datasets hold the spheres only and a subgroup
// `polyhedra` holds the polyhedra as one XDMF Polyhedron mesh at their current pose, one cell per
// body with its id, mass and volume (docs/POLYHEDRA.md §12); a sphere-only scene writes exactly
// what it wrote before.
// The moving columns of one frame (one entry per particle of the store, same order; orientation
// only once the store has held a polyhedron): a frame inside a free-flight jump is written at the
// exact flight pose without moving the simulation's state (docs/MODEL.md §10).
struct SnapshotPose {
  std::span<const Vec3> position_m, velocity_m_s;
  std::span<const Quat> orientation;
};

class SnapshotWriter {
 public:
  explicit SnapshotWriter(std::filesystem::path h5_path);
  ~SnapshotWriter();
  SnapshotWriter(const SnapshotWriter&) = delete;
  SnapshotWriter& operator=(const SnapshotWriter&) = delete;

  // A frame at the store's state; the second form takes the positions, velocities and
  // orientations from `pose` and everything else (radius, id, shape, ...) from the store.
  void write(const ParticleStore& particles, double time_s);
  void write(const ParticleStore& particles, const SnapshotPose& pose, double time_s);
  // Closes the HDF5 file and writes the XDMF index (idempotent).
  void finish();
  std::size_t count() const { return frames_.size(); }
  std::filesystem::path xdmfPath() const;

 private:
  struct Frame {
    struct Polyhedra {
      std::size_t bodies, vertices, topology;  // counts: cells, mesh vertices, topology entries
    };
    std::string group;
    double time_s;
    std::size_t n;  // spheres
    std::optional<Polyhedra> polyhedra;
  };
  std::filesystem::path path_;
  std::int64_t file_ = -1;  // hid_t
  std::vector<Frame> frames_;
};

}  // namespace rocksweep::engine
