#pragma once
// The engine model version. It enters every job hash: bump it whenever a change can alter any
// simulated result, so that stores never mix results of two physics versions under one id.
namespace rocksweep::engine {
inline constexpr const char* kModelVersion = "0.16.0";
// The oldest model version whose results for scenes of spheres only (no `shape` anywhere) are
// bit-identical to this one's in everything but the energy ledger's items (energy.*): the motion,
// the fragments, the PSD, the statuses. Bump it to kModelVersion with any change that can alter
// those (CHANGELOG.md says, per version, whether it did). Sphere-only studies committed on a
// version at or after it (the held-out field validation, which reads counts and sizes) stand for
// this engine.
inline constexpr const char* kSphereResultsSince = "0.12.0";
inline constexpr int kResultFormatVersion = 2;  // version of the result JSON (schemas/result.schema.json)
}  // namespace rocksweep::engine
