// Leaf key paths of a report JSON, as docs/conventions.md names them:
// objects by key, arrays of objects as "[]", the model names under
// `methods` as METHOD, an empty list of records as "KEY[]".
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace starcal::test {

inline void key_paths(const nlohmann::json& j, const std::string& prefix, std::vector<std::string>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string key = prefix == "methods" ? "METHOD" : it.key();
      key_paths(it.value(), prefix.empty() ? key : prefix + "." + key, out);
    }
  } else if (j.is_array() && !j.empty() && j.front().is_object()) {
    for (const auto& e : j) key_paths(e, prefix + "[]", out);
  } else if (j.is_array() && j.empty()) {
    out.push_back(prefix + "[]");  // a list of records that happens to be empty here
  } else {
    out.push_back(prefix);
  }
}

}  // namespace starcal::test
