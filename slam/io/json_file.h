// Reading JSON files with errors that name the file and the byte; the configuration layer
// (`--config FILE`, `--set dotted.key=value`) shared by every tool.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "slam/io/error.h"

namespace loopbench::io {

// Parses a JSON file; InputError naming the file and byte offset on malformed text, or when
// the file cannot be read.
nlohmann::json ReadJsonFile(const std::filesystem::path& file);

// Writes `value` to `file` through a temporary name and a rename, so a reader never sees half a file.
void WriteJsonFileAtomic(const std::filesystem::path& file, const nlohmann::json& value);

// Applies one override "dotted.key=value" to a nested config. The value is parsed as JSON when it
// parses (numbers, true/false, arrays, quoted strings), else taken as a plain string.
// Intermediate objects are created; `origin` names the override in errors (e.g. "--set").
void ApplyOverride(nlohmann::json& config, const std::string& assignment, const std::string& origin = "--set");

// The effective configuration of a tool: the JSON of `config_file` (when not empty) with
// every override applied in order.
nlohmann::json LoadConfig(const std::filesystem::path& config_file, const std::vector<std::string>& overrides);

// Reads the fields of one JSON object into an options struct and rejects keys nobody read:
//   JsonFields fields(json, "loop.corner", source);
//   fields.Read("theta_deg", &options.theta_deg);
//   fields.Finish();   // InputError on an unknown key such as "theta" or "thetadeg"
// Absent keys keep the struct's default. `source` is the file (or "--set") named in errors.
class JsonFields {
 public:
  JsonFields(const nlohmann::json& object, std::string path, std::string source);

  void Read(const char* key, double* value);
  void Read(const char* key, float* value);
  void Read(const char* key, int* value);
  void Read(const char* key, std::int64_t* value);
  void Read(const char* key, std::uint64_t* value);
  void Read(const char* key, bool* value);
  void Read(const char* key, std::string* value);
  void Read(const char* key, std::vector<double>* value);
  // The raw sub-object or value (for nested stages); null when absent. Marks the key as read.
  const nlohmann::json& Child(const char* key);
  bool Has(const char* key) const;
  // Dotted path of a key, for error messages: "loop.corner.theta_deg".
  std::string PathOf(const char* key) const;
  const std::string& source() const { return source_; }
  // InputError on the first key that no Read/Child asked for.
  void Finish() const;

 private:
  const nlohmann::json* Find(const char* key);
  [[noreturn]] void Fail(const char* key, const std::string& expected) const;

  const nlohmann::json& object_;
  std::string path_;
  std::string source_;
  std::vector<std::string> read_;
};

// Runs options.Check() and names `source` (the file, or "--set") in its error, since Check()
// knows the field but not where the value came from.
template <typename Options>
void CheckOptionsFrom(const Options& options, const std::string& source) {
  try {
    options.Check();
  } catch (const InputError& error) {
    throw InputError(source, error.place(), error.problem());
  }
}

// The same for a stage whose options struct is read under different paths (e.g.
// "loop.appearance.significance"): Check() names the field under its own default path, and the
// error is re-labelled to `path` + "." + the field.
template <typename Options>
void CheckOptionsAt(const Options& options, const std::string& path, const std::string& source) {
  try {
    options.Check();
  } catch (const InputError& error) {
    const std::string& place = error.place();
    const size_t dot = place.rfind('.');
    throw InputError(source, path + (dot == std::string::npos ? "." + place : place.substr(dot)), error.problem());
  }
}

}  // namespace loopbench::io
