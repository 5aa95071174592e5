#include "map/map_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "common/atomic_file.h"

namespace holonav::nav {

namespace {

std::string Trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

std::string Unquote(const std::string& s) {
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) {
    return s.substr(1, s.size() - 2);
  }
  return s;
}

/// Strips a trailing comment that is not inside quotes.
std::string StripComment(const std::string& line) {
  char quote = 0;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      return line.substr(0, i);
    }
  }
  return line;
}

Result<double> ParseNumber(const std::string& text, const std::string& where) {
  const std::string t = Trim(text);
  char* end = nullptr;
  const double value = std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(value)) {
    return Error{where + ": \"" + t + "\" is not a finite number"};
  }
  return value;
}

std::string Directory(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

std::string Stem(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const auto dot = name.find_last_of('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

struct Pgm {
  int width = 0, height = 0, maxval = 255;
  std::vector<int> pixels;  ///< row 0 = top of the image
};

Result<Pgm> ReadPgm(const std::string& path) {
  auto contents = common::ReadFile(path);
  if (!contents) return Error{contents.error()};
  const std::string& bytes = *contents;
  std::size_t pos = 0;
  auto next_token = [&]() -> std::string {
    while (pos < bytes.size()) {
      if (std::isspace(static_cast<unsigned char>(bytes[pos]))) {
        ++pos;
      } else if (bytes[pos] == '#') {
        while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
      } else {
        break;
      }
    }
    std::string token;
    while (pos < bytes.size() && !std::isspace(static_cast<unsigned char>(bytes[pos]))) {
      token += bytes[pos++];
    }
    return token;
  };
  const std::string magic = next_token();
  if (magic != "P5" && magic != "P2") {
    return Error{path + ": not a PGM image (magic \"" + magic.substr(0, 8) +
                 "\", expected P5 or P2)"};
  }
  Pgm pgm;
  int* fields[] = {&pgm.width, &pgm.height, &pgm.maxval};
  const char* names[] = {"width", "height", "maxval"};
  for (int i = 0; i < 3; ++i) {
    const std::string token = next_token();
    char* end = nullptr;
    const long value = std::strtol(token.c_str(), &end, 10);
    if (token.empty() || *end != '\0' || value <= 0 || value > 65535 || (i < 2 && value > 100000)) {
      return Error{path + ": bad PGM header (" + names[i] + " \"" + token + "\")"};
    }
    *fields[i] = static_cast<int>(value);
  }
  if (static_cast<long long>(pgm.width) * pgm.height > 400'000'000LL) {
    return Error{path + ": image too large"};
  }
  const std::size_t count = static_cast<std::size_t>(pgm.width) * pgm.height;
  pgm.pixels.resize(count);
  if (magic == "P5") {
    ++pos;  // exactly one whitespace byte after maxval
    const int bytes_per_pixel = pgm.maxval > 255 ? 2 : 1;
    if (bytes.size() < pos + count * bytes_per_pixel) {
      return Error{
          path + ": truncated PGM (" + std::to_string(bytes.size() - std::min(pos, bytes.size())) +
          " bytes of pixel data, expected " + std::to_string(count * bytes_per_pixel) + ")"};
    }
    for (std::size_t i = 0; i < count; ++i) {
      const auto* p =
          reinterpret_cast<const unsigned char*>(bytes.data() + pos + i * bytes_per_pixel);
      pgm.pixels[i] = bytes_per_pixel == 2 ? (p[0] << 8 | p[1]) : p[0];
    }
  } else {
    for (std::size_t i = 0; i < count; ++i) {
      const std::string token = next_token();
      if (token.empty()) return Error{path + ": truncated PGM (P2) at pixel " + std::to_string(i)};
      pgm.pixels[i] = std::atoi(token.c_str());
    }
  }
  for (int& v : pgm.pixels) v = std::clamp(v, 0, pgm.maxval);
  return pgm;
}

}  // namespace

Result<MapMetadata> ReadMapYaml(const std::string& yaml_path) {
  auto contents = common::ReadFile(yaml_path);
  if (!contents) return Error{contents.error()};
  std::map<std::string, std::string> values;
  std::istringstream in(*contents);
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    line = Trim(StripComment(line));
    if (line.empty() || line == "---") continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) {
      return Error{yaml_path + ":" + std::to_string(line_number) + ": expected \"key: value\""};
    }
    values[Trim(line.substr(0, colon))] = Trim(line.substr(colon + 1));
  }
  const std::string where = yaml_path;
  MapMetadata meta;
  for (const char* key : {"image", "resolution", "origin"}) {
    if (!values.count(key)) return Error{where + ": missing key \"" + key + "\""};
  }
  const std::string image = Unquote(values["image"]);
  if (image.empty()) return Error{where + ": image: empty"};
  meta.image_path = image.front() == '/' ? image : Directory(yaml_path) + "/" + image;
  auto resolution = ParseNumber(values["resolution"], where + ": resolution");
  if (!resolution) return Error{resolution.error()};
  if (*resolution <= 0.0) return Error{where + ": resolution: must be > 0"};
  meta.resolution = *resolution;
  std::string origin = values["origin"];
  if (origin.size() < 2 || origin.front() != '[' || origin.back() != ']') {
    return Error{where + ": origin: expected [x, y, yaw]"};
  }
  std::istringstream parts(origin.substr(1, origin.size() - 2));
  std::string part;
  int count = 0;
  while (std::getline(parts, part, ',')) {
    if (count >= 3) return Error{where + ": origin: expected exactly 3 numbers"};
    auto v = ParseNumber(part, where + ": origin[" + std::to_string(count) + "]");
    if (!v) return Error{v.error()};
    meta.origin[count++] = *v;
  }
  if (count != 3) return Error{where + ": origin: expected exactly 3 numbers"};
  if (values.count("negate")) {
    const std::string n = values["negate"];
    if (n == "1" || n == "true" || n == "True") {
      meta.negate = true;
    } else if (n == "0" || n == "false" || n == "False") {
      meta.negate = false;
    } else {
      return Error{where + ": negate: expected 0 or 1, got \"" + n + "\""};
    }
  }
  for (auto [key, target] : {std::pair{"occupied_thresh", &meta.occupied_thresh},
                             std::pair{"free_thresh", &meta.free_thresh}}) {
    if (!values.count(key)) continue;
    auto v = ParseNumber(values[key], where + ": " + key);
    if (!v) return Error{v.error()};
    if (*v < 0.0 || *v > 1.0) return Error{where + ": " + key + ": must be in [0, 1]"};
    *target = *v;
  }
  if (meta.free_thresh > meta.occupied_thresh) {
    return Error{where + ": free_thresh is above occupied_thresh"};
  }
  if (values.count("mode")) {
    const std::string mode = Unquote(values["mode"]);
    if (mode == "trinary") {
      meta.mode = MapMode::kTrinary;
    } else if (mode == "scale") {
      meta.mode = MapMode::kScale;
    } else if (mode == "raw") {
      meta.mode = MapMode::kRaw;
    } else {
      return Error{where + ": mode: unknown mode \"" + mode + "\" (trinary, scale or raw)"};
    }
  }
  return meta;
}

Result<OccupancyGrid> LoadMapServerMap(const std::string& yaml_path) {
  auto meta = ReadMapYaml(yaml_path);
  if (!meta) return Error{meta.error()};
  auto pgm = ReadPgm(meta->image_path);
  if (!pgm) return Error{pgm.error()};
  OccupancyGrid grid;
  grid.width = pgm->width;
  grid.height = pgm->height;
  grid.resolution = meta->resolution;
  grid.origin = meta->origin;
  grid.data.assign(static_cast<std::size_t>(grid.width) * grid.height, kUnknown);
  for (int row = 0; row < pgm->height; ++row) {
    for (int col = 0; col < pgm->width; ++col) {
      const int v = pgm->pixels[static_cast<std::size_t>(row) * pgm->width + col];
      const double p = meta->negate ? static_cast<double>(v) / pgm->maxval
                                    : static_cast<double>(pgm->maxval - v) / pgm->maxval;
      std::int8_t value = kUnknown;
      switch (meta->mode) {
        case MapMode::kTrinary:
          value = p > meta->occupied_thresh ? kOccupied : p < meta->free_thresh ? kFree : kUnknown;
          break;
        case MapMode::kScale:
          if (p > meta->occupied_thresh) {
            value = kOccupied;
          } else if (p < meta->free_thresh) {
            value = kFree;
          } else {
            value = static_cast<std::int8_t>(99.0 * (p - meta->free_thresh) /
                                             (meta->occupied_thresh - meta->free_thresh));
          }
          break;
        case MapMode::kRaw:
          value = v <= 100 ? static_cast<std::int8_t>(v) : kUnknown;
          break;
      }
      grid.At({col, grid.height - 1 - row}) = value;  // PGM row 0 is the top
    }
  }
  return grid;
}

Status WriteMapServerMap(const OccupancyGrid& grid, const std::string& yaml_path) {
  const std::string pgm_name = Stem(yaml_path) + ".pgm";
  const std::string pgm_path = Directory(yaml_path) + "/" + pgm_name;
  std::string pgm = "P5\n# CREATOR: holonav\n" + std::to_string(grid.width) + " " +
                    std::to_string(grid.height) + "\n255\n";
  const std::size_t header = pgm.size();
  pgm.resize(header + static_cast<std::size_t>(grid.width) * grid.height);
  for (int row = 0; row < grid.height; ++row) {
    for (int col = 0; col < grid.width; ++col) {
      const std::int8_t v = grid.At({col, grid.height - 1 - row});
      const unsigned char pixel = v == kUnknown ? 205 : v >= 65 ? 0 : v <= 19 ? 254 : 205;
      pgm[header + static_cast<std::size_t>(row) * grid.width + col] = static_cast<char>(pixel);
    }
  }
  std::ostringstream yaml;
  yaml.precision(17);
  yaml << "image: " << pgm_name << "\nmode: trinary\nresolution: " << grid.resolution
       << "\norigin: [" << grid.origin.x() << ", " << grid.origin.y() << ", " << grid.origin.z()
       << "]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  if (Status s = common::WriteFileAtomically(pgm_path, pgm); !s.ok) return s;
  return common::WriteFileAtomically(yaml_path, yaml.str());
}

Result<OccupancyGrid> LoadMovingAiMap(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{"cannot open " + path};
  std::string word;
  int height = -1, width = -1;
  std::string type;
  while (in >> word) {
    if (word == "type") {
      in >> type;
    } else if (word == "height") {
      in >> height;
    } else if (word == "width") {
      in >> width;
    } else if (word == "map") {
      break;
    } else {
      return Error{path + ": unexpected header word \"" + word + "\" (type, height, width, map)"};
    }
  }
  if (word != "map") return Error{path + ": no \"map\" line"};
  if (height <= 0 || width <= 0 || height > 100000 || width > 100000) {
    return Error{path + ": bad height/width (" + std::to_string(height) + " x " +
                 std::to_string(width) + ")"};
  }
  OccupancyGrid grid;
  grid.width = width;
  grid.height = height;
  grid.resolution = 1.0;
  grid.data.assign(static_cast<std::size_t>(width) * height, kOccupied);
  std::string row;
  std::getline(in, row);  // the rest of the "map" line
  for (int r = 0; r < height; ++r) {
    if (!std::getline(in, row)) {
      return Error{path + ": truncated: " + std::to_string(r) + " of " + std::to_string(height) +
                   " rows"};
    }
    if (!row.empty() && row.back() == '\r') row.pop_back();
    if (static_cast<int>(row.size()) < width) {
      return Error{path + ": row " + std::to_string(r) + " has " + std::to_string(row.size()) +
                   " characters, expected " + std::to_string(width)};
    }
    for (int c = 0; c < width; ++c) {
      const char ch = row[c];
      std::int8_t v;
      if (ch == '.' || ch == 'G' || ch == 'S') {
        v = kFree;
      } else if (ch == '@' || ch == 'O' || ch == 'T' || ch == 'W') {
        v = kOccupied;
      } else {
        return Error{path + ": row " + std::to_string(r) + " column " + std::to_string(c) +
                     ": unknown terrain '" + std::string(1, ch) + "'"};
      }
      grid.At({c, height - 1 - r}) = v;
    }
  }
  return grid;
}

Cell MovingAiToCell(const OccupancyGrid& grid, int x, int y) { return {x, grid.height - 1 - y}; }

Eigen::Vector2d CellToMovingAi(const OccupancyGrid& grid, const Eigen::Vector2d& cell_xy) {
  return {cell_xy.x(), grid.height - 1 - cell_xy.y()};
}

Result<std::vector<MovingAiProblem>> LoadMovingAiScenarios(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{"cannot open " + path};
  std::string line;
  std::vector<MovingAiProblem> problems;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("version", 0) == 0 || line.find_first_not_of(" \t\r") == std::string::npos)
      continue;
    std::istringstream fields(line);
    MovingAiProblem p;
    std::string map_name;
    int w, h;
    if (!(fields >> p.bucket >> map_name >> w >> h >> p.start_x >> p.start_y >> p.goal_x >>
          p.goal_y >> p.optimal_length)) {
      return Error{path + ":" + std::to_string(number) + ": expected 9 tab-separated fields"};
    }
    problems.push_back(p);
  }
  return problems;
}

}  // namespace holonav::nav
