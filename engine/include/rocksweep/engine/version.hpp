#pragma once
// The engine model version. It enters every job hash: bump it whenever a change can alter any
// simulated result, so that stores never mix results of two physics versions under one id.
namespace rocksweep::engine {
inline constexpr const char* kModelVersion = "0.7.0";
inline constexpr int kResultFormatVersion = 2;  // version of the result JSON (schemas/result.schema.json)
}  // namespace rocksweep::engine
