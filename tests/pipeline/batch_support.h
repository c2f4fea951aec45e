// Reading aplod batch's batch.csv in tests.
#pragma once

#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "tests/test_support.h"

namespace aplod {

struct BatchRow {
  std::string status, triangles, error;
  double seconds = 0, peak_mib = 0;
  int levels = 0;
  unsigned long long map_bytes = 0;
};

// One CSV line's fields ("..." quoting with "" inside).
inline std::vector<std::string> csvFields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"')
      fields.back() += '"', ++i;
    else if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted)
      fields.emplace_back();
    else
      fields.back() += c;
  }
  return fields;
}

// Asset name -> its row; empty if the file is missing or its header is not batch.csv's.
inline std::map<std::string, BatchRow> readBatchCsv(const std::string& path) {
  std::map<std::string, BatchRow> rows;
  const std::string text = test::readAll(path);
  size_t begin = 0;
  bool header = true;
  while (begin < text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(begin, end - begin);
    begin = end + 1;
    if (header) {
      if (line != "asset,status,seconds,peak_mib,levels,triangles,map_bytes,error") return rows;
      header = false;
      continue;
    }
    const std::vector<std::string> f = csvFields(line);
    if (f.size() != 8) continue;
    BatchRow r;
    r.status = f[1];
    r.seconds = std::atof(f[2].c_str());
    r.peak_mib = std::atof(f[3].c_str());
    r.levels = std::atoi(f[4].c_str());
    r.triangles = f[5];
    r.map_bytes = std::strtoull(f[6].c_str(), nullptr, 10);
    r.error = f[7];
    rows[f[0]] = r;
  }
  return rows;
}

}  // namespace aplod
