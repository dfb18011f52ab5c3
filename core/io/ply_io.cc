// PLY clouds: the reader (header, ASCII and binary little-endian bodies) and
// PointCloudToPly.

#include "core/io/point_cloud_io.h"
#include "core/io/point_cloud_io_internal.h"
#include "core/io/text_parsing.h"
#include "core/io/yaml_text.h"

#include <Eigen/Core>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace calib {
namespace point_cloud_internal {
namespace {

// A word of the file in a message: printable, and short.
std::string Shown(std::string_view word) { return PrintableText(word, 40); }

// The whitespace-separated words of a PLY line (no commas, brackets or
// comments there), into *words (cleared; capacity reused).
void SplitWords(std::string_view line, std::vector<std::string_view>* words) {
  words->clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSpace(line[i])) ++i;
    const size_t begin = i;
    while (i < line.size() && !IsSpace(line[i])) ++i;
    if (i > begin) words->push_back(line.substr(begin, i - begin));
  }
}

enum class PlyType {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kFloat32,
  kFloat64
};

bool PlyTypeFromName(std::string_view name, PlyType* type) {
  struct Entry {
    const char* name;
    const char* alias;
    PlyType type;
  };
  static constexpr Entry kTypes[] = {
      {"char", "int8", PlyType::kInt8},
      {"uchar", "uint8", PlyType::kUint8},
      {"short", "int16", PlyType::kInt16},
      {"ushort", "uint16", PlyType::kUint16},
      {"int", "int32", PlyType::kInt32},
      {"uint", "uint32", PlyType::kUint32},
      {"float", "float32", PlyType::kFloat32},
      {"double", "float64", PlyType::kFloat64},
  };
  for (const Entry& entry : kTypes) {
    if (name == entry.name || name == entry.alias) {
      *type = entry.type;
      return true;
    }
  }
  return false;
}

size_t PlyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

bool IsIntegerType(PlyType type) {
  return type != PlyType::kFloat32 && type != PlyType::kFloat64;
}

// Little-endian loads byte by byte: no alignment needed, and correct on any
// host (compilers turn them into one load on a little-endian one).
template <typename Unsigned>
Unsigned LoadLittleEndian(const char* data) {
  unsigned char bytes[sizeof(Unsigned)];
  std::memcpy(bytes, data, sizeof(Unsigned));
  Unsigned value = 0;
  for (size_t i = 0; i < sizeof(Unsigned); ++i)
    value |= static_cast<Unsigned>(bytes[i]) << (8 * i);
  return value;
}

template <typename T, typename Unsigned>
T BitCast(Unsigned bits) {
  static_assert(sizeof(T) == sizeof(Unsigned));
  T value;
  std::memcpy(&value, &bits, sizeof(T));
  return value;
}

// The value of `type` at `data` (PlyTypeSize(type) readable bytes).
double LoadPlyValue(const char* data, PlyType type) {
  switch (type) {
    case PlyType::kInt8:
      return BitCast<int8_t>(LoadLittleEndian<uint8_t>(data));
    case PlyType::kUint8:
      return LoadLittleEndian<uint8_t>(data);
    case PlyType::kInt16:
      return BitCast<int16_t>(LoadLittleEndian<uint16_t>(data));
    case PlyType::kUint16:
      return LoadLittleEndian<uint16_t>(data);
    case PlyType::kInt32:
      return BitCast<int32_t>(LoadLittleEndian<uint32_t>(data));
    case PlyType::kUint32:
      return LoadLittleEndian<uint32_t>(data);
    case PlyType::kFloat32:
      return BitCast<float>(LoadLittleEndian<uint32_t>(data));
    case PlyType::kFloat64:
      return BitCast<double>(LoadLittleEndian<uint64_t>(data));
  }
  return 0.0;
}

void AppendLittleEndian(uint64_t bits, std::string* out) {
  for (int i = 0; i < 8; ++i)
    out->push_back(static_cast<char>((bits >> (8 * i)) & 0xFF));
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // of the value, or of a list's items
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;  // of a list's count
  int role = -1;  // index into kColumnNames in the vertex element, else -1
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
  int line = 0;
  std::string_view line_text;
  bool is_vertex = false;

  bool HasLists() const {
    return std::any_of(properties.begin(),
                       properties.end(),
                       [](const PlyProperty& p) { return p.is_list; });
  }
  // Bytes of one binary instance without lists; of its fixed part with lists
  // (each list's count, no items).
  size_t MinBinarySize() const {
    size_t size = 0;
    for (const PlyProperty& p : properties)
      size += PlyTypeSize(p.is_list ? p.count_type : p.type);
    return size;
  }
};

enum class PlyFormat { kUnknown, kAscii, kBinaryLittleEndian };

struct PlyHeader {
  PlyFormat format = PlyFormat::kUnknown;
  std::vector<PlyElement> elements;
  int vertex_index = -1;
  bool normals = false;
  size_t body_offset = 0;  // from the start of the content
};

// The header; false with *error naming the line.
bool ParsePlyHeader(std::string_view content,
                    const std::string& path,
                    PlyHeader* header,
                    LineReader* reader,
                    std::string* error) {
  std::string_view line;
  const auto fail_here = [&](std::string message) {
    *error =
        ParseError{
            path, reader->line_number(), std::string(line), std::move(message)}
            .ToString();
    return false;
  };
  std::vector<std::string_view> words;
  if (!reader->Next(&line) || (SplitWords(line, &words), words.size() != 1) ||
      words[0] != "ply") {
    if (reader->line_number() == 0) {
      *error = path + ": empty file, not a PLY file";
      return false;
    }
    return fail_here("not a PLY file (the first line must be 'ply')");
  }
  bool seen_format = false;
  while (true) {
    if (!reader->Next(&line)) {
      *error = path + ": the PLY header has no end_header line";
      return false;
    }
    SplitWords(line, &words);
    if (words.empty()) continue;
    const std::string_view keyword = words[0];
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "end_header") {
      if (words.size() != 1) return fail_here("expected 'end_header' alone");
      break;
    }
    if (keyword == "format") {
      if (seen_format) return fail_here("a second format line");
      seen_format = true;
      double version = 0.0;
      if (words.size() != 3 || !ParseFiniteDouble(words[2], &version) ||
          version != 1.0) {
        return fail_here(
            "expected 'format ascii 1.0' or 'format binary_little_endian "
            "1.0'");
      }
      if (words[1] == "ascii") {
        header->format = PlyFormat::kAscii;
      } else if (words[1] == "binary_little_endian") {
        header->format = PlyFormat::kBinaryLittleEndian;
      } else if (words[1] == "binary_big_endian") {
        return fail_here(
            "binary_big_endian PLY is not supported (only ascii and "
            "binary_little_endian; convert the file, e.g. with "
            "CloudCompare or Open3D)");
      } else {
        return fail_here("unknown PLY format '" + Shown(words[1]) +
                         "' (ascii or binary_little_endian)");
      }
      continue;
    }
    if (keyword == "element") {
      if (words.size() != 3)
        return fail_here("expected 'element <name> <count>'");
      PlyElement element;
      element.name = std::string(words[1]);
      const std::string_view count = words[2];
      const std::from_chars_result result = std::from_chars(
          count.data(), count.data() + count.size(), element.count);
      if (result.ec == std::errc::result_out_of_range &&
          result.ptr == count.data() + count.size()) {
        return fail_here("element count '" + Shown(count) + "' is too large");
      }
      if (result.ec != std::errc() ||
          result.ptr != count.data() + count.size()) {
        return fail_here("element count '" + Shown(count) +
                         "' is not a non-negative integer");
      }
      element.line = reader->line_number();
      element.line_text = line;
      if (element.name == "vertex") {
        if (header->vertex_index >= 0)
          return fail_here("a second vertex element");
        element.is_vertex = true;
        header->vertex_index = static_cast<int>(header->elements.size());
      }
      header->elements.push_back(std::move(element));
      continue;
    }
    if (keyword == "property") {
      if (header->elements.empty())
        return fail_here("property before any element");
      PlyElement& element = header->elements.back();
      PlyProperty property;
      if (words.size() >= 2 && words[1] == "list") {
        if (words.size() != 5) {
          return fail_here(
              "expected 'property list <count type> <item type> <name>'");
        }
        property.is_list = true;
        if (!PlyTypeFromName(words[2], &property.count_type))
          return fail_here("unknown property type '" + Shown(words[2]) + "'");
        if (!IsIntegerType(property.count_type)) {
          return fail_here("list count type '" + Shown(words[2]) +
                           "' is not an integer type");
        }
        if (!PlyTypeFromName(words[3], &property.type))
          return fail_here("unknown property type '" + Shown(words[3]) + "'");
        property.name = std::string(words[4]);
        if (element.is_vertex) {
          return fail_here("list property '" + Shown(property.name) +
                           "' in the vertex element is not supported");
        }
      } else {
        if (words.size() != 3)
          return fail_here("expected 'property <type> <name>'");
        if (!PlyTypeFromName(words[1], &property.type))
          return fail_here("unknown property type '" + Shown(words[1]) + "'");
        property.name = std::string(words[2]);
      }
      if (element.is_vertex) {
        for (int k = 0; k < 6; ++k) {
          if (property.name != kColumnNames[k]) continue;
          // Only the properties read need to be unique; the others are
          // skipped (and a set of every name would cost memory on a hostile
          // header).
          for (const PlyProperty& other : element.properties) {
            if (other.role == k)
              return fail_here("vertex property '" + Shown(property.name) +
                               "' given twice");
          }
          property.role = k;
        }
      }
      element.properties.push_back(std::move(property));
      continue;
    }
    return fail_here(
        "unknown PLY header line (expected comment, obj_info, format, element, "
        "property or end_header)");
  }
  if (!seen_format) return fail_here("no format line before end_header");
  header->body_offset = content.size() - reader->rest().size();
  if (header->vertex_index < 0) {
    *error = path + ": no vertex element in the PLY header";
    return false;
  }
  const PlyElement& vertex = header->elements[header->vertex_index];
  bool has[6] = {false, false, false, false, false, false};
  for (const PlyProperty& p : vertex.properties) {
    if (p.role >= 0) has[p.role] = true;
  }
  const auto fail_vertex = [&](std::string message) {
    *error = ParseError{path,
                        vertex.line,
                        std::string(vertex.line_text),
                        std::move(message)}
                 .ToString();
    return false;
  };
  for (int k = 0; k < 3; ++k) {
    if (!has[k]) {
      return fail_vertex(std::string("the vertex element has no '") +
                         kColumnNames[k] + "' property");
    }
  }
  if (has[3] || has[4] || has[5]) {
    if (!(has[3] && has[4] && has[5])) {
      std::string named, missing;
      for (int k = 3; k < 6; ++k) {
        std::string& list = has[k] ? named : missing;
        if (!list.empty()) list += ", ";
        list += kColumnNames[k];
      }
      return fail_vertex("the vertex element has " + named + " but not " +
                         missing + " (normals need all three)");
    }
    header->normals = true;
  }
  return true;
}

// "vertex 17 of 100" (1-based).
std::string InstanceName(const PlyElement& element, uint64_t index) {
  return Shown(element.name) + " " + std::to_string(index + 1) + " of " +
         std::to_string(element.count);
}

// Adds the vertex `index` of `element` to *builder: the point coordinates[0..2]
// and, when the header has normals, the normal coordinates[3..5] under
// CloudBuilder's rules. `locate(message)` is the error text that places
// `message` where the vertex is (its line in ASCII, its byte offset in binary).
// A bad normal gives false with *error; the first (0, 0, 0) normal sets
// *zero_normal_error to the error to report should other points have normals.
template <typename Locate>
bool AddPlyVertex(const double (&coordinates)[6],
                  bool normals,
                  const PlyElement& element,
                  uint64_t index,
                  const Locate& locate,
                  CloudBuilder* builder,
                  std::string* zero_normal_error,
                  std::string* error) {
  const Eigen::Vector3d point(coordinates[0], coordinates[1], coordinates[2]);
  const std::string range_error = CoordinateRangeError("point", point.data());
  if (!range_error.empty()) {
    *error = locate(InstanceName(element, index) + ": " + range_error);
    return false;
  }
  if (!normals) {
    builder->Add(point);
    return true;
  }
  const Eigen::Vector3d normal(coordinates[3], coordinates[4], coordinates[5]);
  std::string what;
  switch (builder->Add(point, normal, &what)) {
    case NormalCheck::kOk:
      break;
    case NormalCheck::kFirstZero:
      *zero_normal_error = locate(InstanceName(element, index) + ": " +
                                  CloudBuilder::kZeroNormalMessage);
      break;
    case NormalCheck::kBadNorm:
      *error = locate(InstanceName(element, index) + ": " + what);
      return false;
  }
  return true;
}

bool IsAllSpace(std::string_view text) {
  return std::all_of(
      text.begin(), text.end(), [](char c) { return IsSpace(c) || c == '\n'; });
}

// The body of an ASCII PLY: one element instance per non-blank line.
bool ParsePlyAscii(const PlyHeader& header,
                   const std::string& path,
                   LineReader* reader,
                   CloudBuilder* builder,
                   std::string* error) {
  std::string_view line;
  // The error text for `message` on the current line.
  const auto locate = [&](std::string message) {
    return ParseError{
        path, reader->line_number(), std::string(line), std::move(message)}
        .ToString();
  };
  const auto fail = [&](std::string message) {
    *error = locate(std::move(message));
    return false;
  };
  std::string zero_normal_error;
  std::vector<std::string_view> words;
  std::string what;
  for (const PlyElement& element : header.elements) {
    if (element.properties.empty()) continue;  // occupies no line
    if (element.is_vertex) {
      // At least "v v v\n" per vertex: a hostile count reserves no more than
      // the text can hold.
      const uint64_t max_count =
          reader->rest().size() / (2 * element.properties.size()) + 1;
      builder->Reserve(static_cast<size_t>(std::min(element.count, max_count)));
    }
    for (uint64_t index = 0; index < element.count; ++index) {
      do {
        if (!reader->Next(&line)) {
          *error = path + ": file ends in " + InstanceName(element, index) +
                   " (after line " + std::to_string(reader->line_number()) +
                   ")";
          return false;
        }
        SplitWords(line, &words);
      } while (words.empty());
      const size_t num_words = words.size();
      double coordinates[6] = {0, 0, 0, 0, 0, 0};
      uint64_t expected = 0;  // values the line needs, as far as known
      bool expected_known = true;
      const auto check_number = [&](size_t i, int role) {
        double value = 0.0;
        const NumberKind kind = ClassifyNumber(words[i], &value);
        // A skipped property may hold NaN (a curvature PCL could not
        // estimate); a read one may not.
        if (kind == NumberKind::kFinite) {
          if (role >= 0) coordinates[role] = value;
          return true;
        }
        if (role < 0 && kind != NumberKind::kNotANumber) return true;
        std::string label = "field " + std::to_string(i + 1);
        if (role >= 0) label += std::string(" (") + kColumnNames[role] + ")";
        what = InstanceName(element, index) + ": " +
               BadNumberMessage(label, words[i], kind);
        return false;
      };
      for (const PlyProperty& property : element.properties) {
        if (!property.is_list) {
          if (expected < num_words && !check_number(expected, property.role))
            return fail(what);
          ++expected;
          continue;
        }
        if (expected >= num_words) {
          ++expected;
          expected_known = false;
          break;
        }
        double count = 0.0;
        const std::string_view count_word = words[expected];
        // A count beyond the line's length is as wrong as any larger one;
        // 2^53 keeps the arithmetic exact.
        if (!ParseFiniteDouble(count_word, &count) || count < 0.0 ||
            count != std::floor(count) || count > 9007199254740992.0) {
          return fail(InstanceName(element, index) + ": list '" +
                      Shown(property.name) + "' count '" + Shown(count_word) +
                      "' is not a non-negative integer");
        }
        ++expected;
        const uint64_t num_items = static_cast<uint64_t>(count);
        const uint64_t in_line = std::min<uint64_t>(
            num_items, num_words - std::min<uint64_t>(expected, num_words));
        for (uint64_t j = 0; j < in_line; ++j) {
          if (!check_number(expected + j, -1)) return fail(what);
        }
        expected += num_items;
      }
      if (expected != num_words) {
        return fail(InstanceName(element, index) + ": expected " +
                    (expected_known ? "" : "at least ") +
                    std::to_string(expected) + " values, found " +
                    std::to_string(num_words));
      }
      if (!element.is_vertex) continue;
      if (!AddPlyVertex(coordinates,
                        header.normals,
                        element,
                        index,
                        locate,
                        builder,
                        &zero_normal_error,
                        error)) {
        return false;
      }
    }
  }
  while (reader->Next(&line)) {
    if (!IsAllSpace(line)) {
      return fail("a line after the last element ('" +
                  Shown(header.elements.back().name) + "', " +
                  std::to_string(header.elements.back().count) +
                  " in the header)");
    }
  }
  if (builder->ZeroAmongNormals()) {
    *error = zero_normal_error;
    return false;
  }
  return true;
}

// The body of a binary little-endian PLY, from header.body_offset.
bool ParsePlyBinary(std::string_view content,
                    const PlyHeader& header,
                    const std::string& path,
                    CloudBuilder* builder,
                    std::string* error) {
  const auto fail = [&](size_t offset, std::string message) {
    *error = path + ": byte " + std::to_string(offset) + ": " + message;
    return false;
  };
  const auto fail_end = [&](const PlyElement& element, uint64_t index) {
    return fail(content.size(), "file ends in " + InstanceName(element, index));
  };
  std::string zero_normal_error;
  const char* const data = content.data();
  size_t offset = header.body_offset;
  for (const PlyElement& element : header.elements) {
    if (element.properties.empty()) continue;  // occupies no byte
    const size_t remaining = content.size() - offset;
    if (!element.HasLists()) {
      const size_t size = element.MinBinarySize();
      // The instances the file holds in full: a count of 10^18 neither
      // reserves nor loops more than the bytes allow.
      const uint64_t available =
          std::min<uint64_t>(element.count, remaining / size);
      if (element.is_vertex) {
        builder->Reserve(static_cast<size_t>(available));
        struct Read {
          size_t offset;  // in the instance
          PlyType type;
          int role;
        };
        std::vector<Read> reads;
        size_t in_instance = 0;
        for (const PlyProperty& p : element.properties) {
          if (p.role >= 0) reads.push_back({in_instance, p.type, p.role});
          in_instance += PlyTypeSize(p.type);
        }
        for (uint64_t index = 0; index < available; ++index) {
          const size_t base = offset + static_cast<size_t>(index) * size;
          double coordinates[6] = {0, 0, 0, 0, 0, 0};
          for (const Read& read : reads) {
            const double value =
                LoadPlyValue(data + base + read.offset, read.type);
            if (!std::isfinite(value)) {
              return fail(base + read.offset,
                          InstanceName(element, index) + ": " +
                              kColumnNames[read.role] + " is NaN or infinite");
            }
            coordinates[read.role] = value;
          }
          const auto locate = [&](const std::string& message) {
            return path + ": byte " + std::to_string(base) + ": " + message;
          };
          if (!AddPlyVertex(coordinates,
                            header.normals,
                            element,
                            index,
                            locate,
                            builder,
                            &zero_normal_error,
                            error)) {
            return false;
          }
        }
      }
      if (available < element.count) return fail_end(element, available);
      offset += static_cast<size_t>(available) * size;
      continue;
    }
    // With lists each instance takes at least one byte (a count), so this loop
    // ends with the bytes whatever the count says.
    for (uint64_t index = 0; index < element.count; ++index) {
      for (const PlyProperty& p : element.properties) {
        const size_t left = content.size() - offset;
        if (!p.is_list) {
          const size_t size = PlyTypeSize(p.type);
          if (left < size) return fail_end(element, index);
          offset += size;
          continue;
        }
        const size_t count_size = PlyTypeSize(p.count_type);
        if (left < count_size) return fail_end(element, index);
        const double count = LoadPlyValue(data + offset, p.count_type);
        if (count < 0.0) {
          return fail(offset,
                      InstanceName(element, index) + ": list '" +
                          Shown(p.name) + "' has a negative count (" +
                          Short(count) + ")");
        }
        const size_t item_size = PlyTypeSize(p.type);
        // count is an integer below 2^32: exact as a double.
        const uint64_t num_items = static_cast<uint64_t>(count);
        if (num_items > (left - count_size) / item_size)
          return fail_end(element, index);
        offset += count_size + static_cast<size_t>(num_items) * item_size;
      }
    }
  }
  const std::string_view rest = content.substr(offset);
  if (!IsAllSpace(rest)) {
    return fail(
        offset,
        std::to_string(rest.size()) + " bytes after the last element ('" +
            Shown(header.elements.back().name) + "', " +
            std::to_string(header.elements.back().count) + " in the header)");
  }
  if (builder->ZeroAmongNormals()) {
    *error = zero_normal_error;
    return false;
  }
  return true;
}

}  // namespace

bool ParsePly(std::string_view content,
              const std::string& path,
              PointCloud* cloud,
              std::string* error) {
  // Offsets count from the start of the file, byte order mark included.
  const size_t bom = content.size() - StripUtf8Bom(content).size();
  LineReader reader(content.substr(bom));
  PlyHeader header;
  if (!ParsePlyHeader(content, path, &header, &reader, error)) return false;
  CloudBuilder builder(header.normals);
  const bool ok = header.format == PlyFormat::kAscii
                      ? ParsePlyAscii(header, path, &reader, &builder, error)
                      : ParsePlyBinary(content, header, path, &builder, error);
  if (!ok) return false;
  if (builder.size() == 0) {
    *error = path + ": no points";
    return false;
  }
  *cloud = builder.Finish();
  return true;
}

}  // namespace point_cloud_internal

using point_cloud_internal::AppendLittleEndian;
using point_cloud_internal::BitCast;
using point_cloud_internal::kColumnNames;

std::string PointCloudToPly(const PointCloud& cloud,
                            bool binary,
                            const std::string& comment) {
  const bool normals = cloud.has_normals();
  std::string out = "ply\n";
  out += binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n";
  if (!comment.empty()) {
    std::string line = comment;
    std::replace(line.begin(), line.end(), '\n', ' ');
    std::replace(line.begin(), line.end(), '\r', ' ');
    out += "comment " + line + "\n";
  }
  out += "element vertex " + std::to_string(cloud.points.size()) + "\n";
  for (int k = 0; k < (normals ? 6 : 3); ++k)
    out += std::string("property double ") + kColumnNames[k] + "\n";
  out += "end_header\n";
  const size_t values_per_point = normals ? 6 : 3;
  if (binary) {
    out.reserve(out.size() + cloud.points.size() * values_per_point * 8);
  }
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    double values[6];
    for (int k = 0; k < 3; ++k) values[k] = cloud.points[i][k];
    if (normals) {
      for (int k = 0; k < 3; ++k) values[3 + k] = cloud.normals[i][k];
    }
    for (size_t k = 0; k < values_per_point; ++k) {
      if (binary) {
        AppendLittleEndian(BitCast<uint64_t>(values[k]), &out);
      } else {
        out += FormatDouble(values[k]);
        out += k + 1 < values_per_point ? ' ' : '\n';
      }
    }
  }
  return out;
}

}  // namespace calib
