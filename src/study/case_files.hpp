#pragma once
/// Reading a case folder's JSON files (summary.json, progress.json, study.json) while cases may be
/// missing, unfinished or being written: a missing or unreadable file reads as null, never throws.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "io/atomic_file.hpp"

namespace talus::study {

inline nlohmann::json read_json_or_null(const std::filesystem::path& p) {
  try {
    return nlohmann::json::parse(io::read_file(p));
  } catch (const std::exception&) {
    return nlohmann::json();
  }
}

}  // namespace talus::study
