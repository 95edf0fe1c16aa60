// Reading a JSON file with errors that name it (run records, eval results). Torch-free.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace langground::trainer {

// Throws std::runtime_error naming `path` if it cannot be read or is not valid JSON.
nlohmann::json read_json_file(const std::string& path);

}  // namespace langground::trainer
