#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace calib {

// `text` made safe for a one-line terminal message: printable ASCII as is,
// tab as \t, every other byte (newline, NUL, UTF-8) as \xNN; at most
// max_chars characters, then "...".
std::string PrintableText(std::string_view text, size_t max_chars = 120);

// A parse failure that names where it happened. ToString() gives the
// user-facing message
//   "<path>:<line>: <message>: '<text>'"      (line > 0)
//   "<path>: <message>"                        (line == 0: the file as a whole)
struct ParseError {
  std::string path;
  int line =
      0;  // 1-based line number; 0 when the error is about the whole file
  std::string text;  // the offending line, as in the file (without its newline)
  std::string message;
  std::string ToString() const;
};

// The whole content of a file. False, with *error = "<path>: <reason>" (reason
// = strerror), when it cannot be opened or read (missing, a directory, no
// permission); *content is then unchanged. A regular file read is noted as an
// input (input_files.h): no output of the run may replace it.
bool ReadTextFile(const std::string& path,
                  std::string* content,
                  std::string* error);

// ReadTextFile for the readers that report a ParseError: false with *error =
// {path, 0, "", <reason>} (ReadTextFile's message without its "<path>: ",
// which ParseError::ToString adds), e.g. "poses.txt: No such file or
// directory".
bool ReadTextFile(const std::string& path,
                  std::string* content,
                  ParseError* error);

// Appends `comment` to *out as '#' lines, one per line of `comment` ("# text",
// or "#" for an empty line); one final '\n' of `comment` does not start
// another line. With drop_cr, a '\r' ending a line is dropped (CRLF text).
// `comment` must not be empty.
void AppendCommentLines(std::string_view comment,
                        bool drop_cr,
                        std::string* out);

// `content` without a leading UTF-8 byte order mark (Windows editors write
// one), which is not part of the first line.
std::string_view StripUtf8Bom(std::string_view content);

// The size limit of the text readers: "" when `content` has at most
// max_mib MiB, else "<N> bytes, more than the <max_mib> MiB <what> may have"
// (what: "a frame list"), for the reader to prefix with its path.
std::string TextSizeError(std::string_view content,
                          int max_mib,
                          std::string_view what);

// The same limit for a size known before reading (a file's size on disk):
// "" or "<num_bytes> bytes, more than the <max_mib> MiB <what> may have".
std::string TextSizeErrorForBytes(size_t num_bytes,
                                  int max_mib,
                                  std::string_view what);

// The first step of the text readers: false with *size_error =
// TextSizeError(*content, max_mib, what) when *content is larger than max_mib
// MiB (*content then unchanged), else true with the leading UTF-8 byte order
// mark dropped from *content (StripUtf8Bom).
bool PrepareText(std::string_view* content,
                 int max_mib,
                 std::string_view what,
                 std::string* size_error);

// Whether `c` is white space in the text formats: ' ', '\t', '\r', '\v' or
// '\f' (a stray '\r' counts, so CRLF lines need no special case).
bool IsSpaceChar(char c);

// `text` without leading and trailing IsSpaceChar characters.
std::string_view TrimSpaces(std::string_view text);

// The fields of `text` separated by runs of IsSpaceChar characters (none
// empty): " a  b\tc " -> {"a", "b", "c"}; "" and "  " give {}.
std::vector<std::string_view> SplitSpaceFields(std::string_view text);

// The lines of `content`, split at '\n'; a trailing '\r' of each line is
// dropped (CRLF files), and a final line without newline counts. A final '\n'
// does not start another line: "a\nb\n" and "a\nb" both give {"a", "b"}; ""
// gives {}.
std::vector<std::string_view> SplitLines(std::string_view content);

// SplitLines one line at a time, for readers of large files (a vector of 10^7
// lines is 160 MB). The lines are views into `content`, which must outlive
// the reader.
class LineReader {
 public:
  explicit LineReader(std::string_view content) : rest_(content) {}
  // The next line, as SplitLines gives it; false after the last one.
  bool Next(std::string_view* line);
  // The 1-based number of the line Next returned last (0 before the first).
  int line_number() const { return line_number_; }
  // What follows the line Next returned last (after its '\n').
  std::string_view rest() const { return rest_; }

 private:
  std::string_view rest_;
  int line_number_ = 0;
};

// `line` up to its first '#' (a comment runs to the end of the line).
std::string_view StripComment(std::string_view line);

// The fields of a numeric line under the rules of docs/formats.md: spaces, tabs
// and commas separate fields (runs of them count once); '[', ']', '(', ')' are
// ignored; '#' starts a comment. "[1, 2, 3] (4,5,6)" ->
// {"1","2","3","4","5","6"}. Brackets separate like spaces
// ("[1][2]" -> {"1","2"}), and so do '\r', '\v' and '\f'.
std::vector<std::string_view> TokenizeNumericLine(std::string_view line);

// Parses the whole token as a finite double (strtod syntax: "1", "-2.5e-3",
// "+.5"). False for anything else, including "nan", "inf", "1.0x", "" and
// values that overflow. Decimal only (no hexadecimal "0x1p3"), no surrounding
// spaces, and independent of the C locale ('.' is always the decimal point). A
// value too small for a double ("1e-400") is a number and reads as (signed)
// zero. *value is unchanged when false.
bool ParseFiniteDouble(std::string_view token, double* value);

// What a field of a numeric line is (ParseNumericTable's classification).
enum class NumberKind {
  kFinite,      // a finite double (possibly an underflow to zero)
  kNonFinite,   // "nan", "inf", "infinity" in any case, with an optional sign
  kOverflow,    // decimal syntax, but too large for a double ("1e999")
  kNotANumber,  // anything else
};

// Classifies `token` under ParseFiniteDouble's syntax; *value is written only
// for kFinite.
NumberKind ClassifyNumber(std::string_view token, double* value);

// The message for a field that is not a finite number, `label` naming it
// ("field 3"): "<label> 'abc' is not a number", "<label> is NaN or infinite",
// "<label> '1e999' is too large for a double"; the token as PrintableText
// (at most 60 characters). CHECKs that kind is not kFinite.
std::string BadNumberMessage(std::string_view label,
                             std::string_view token,
                             NumberKind kind);

// One line under ParseNumericTable's rules, for readers that stream large
// files line by line. Returns the number of fields (TokenizeNumericLine; 0 for
// a blank or comment-only line). *values gets the fields that are finite
// numbers (cleared first; its capacity is reused, so a loop allocates nothing
// per line). *bad_field is "" when every field is a finite number, else the
// message of the first one that is not (BadNumberMessage with "field <i>").
// *header_like is true when the line contains a letter and none of its fields
// is a number (nan, inf and 1e999 count as numbers): the first line with
// fields is then a header. None may be null.
int ReadNumericLine(std::string_view line,
                    std::vector<double>* values,
                    std::string* bad_field,
                    bool* header_like);

// The largest magnitude a coordinate may have in the input formats (a point,
// a position or a translation component, in metres): 1000 km. No calibration
// rig is larger, and a value beyond it is a wrong column, a unit mix-up or a
// corrupted number ("1e308"), which would otherwise end in a degeneracy
// message far from the line that caused it.
inline constexpr double kMaxCoordinate_m = 1e6;

// "" when each of the `count` values at `coordinates_m` is finite and at most
// kMaxCoordinate_m in magnitude; else the message for the first that is not,
// `label` naming the group ("point", "translation") and the component by x, y,
// z (count 3; "[i]" otherwise): "translation y 1e+308 m is beyond the 1e6 m a
// coordinate may have", "point x is NaN or infinite". Every reader says it the
// same way.
std::string CoordinateRangeError(std::string_view label,
                                 const double* coordinates_m,
                                 int count = 3);

// A table of numbers read from text: one row per data line.
struct NumericTable {
  std::vector<std::vector<double>> rows;
  std::vector<int> line_numbers;      // 1-based line of each row in the file
  std::optional<std::string> header;  // the header line, when the file had one
};

// Parses `content` as a numeric table. Blank and comment-only lines are skipped
// (so is any line without fields, such as a lone "]"). The first non-blank line
// is a header when it contains a letter and none of its fields is a number (so
// "nan 1 2" is data, and an error); for this test "nan", "inf" and "1e999"
// count as numbers, so a first line of NaNs is an error, not a header. A header
// is kept without its comment and surrounding spaces. Every data line must have
// a number of fields listed in `allowed_columns` (e.g. {6}, or {14, 32}; must
// not be empty), each a finite number; the first line that does not gives false
// and *error naming that line, its text and what is wrong. A bad field is
// reported before a wrong count: "field 3 'abc' is not a number", "field 2 is
// NaN or infinite", "field 2 '1e999' is too large for a double", "expected 6
// numbers, found 5", "expected 14 or 32 numbers, found 5". A header-like line
// after the first data line is a data line with a bad field. A leading UTF-8
// byte order mark is ignored. `path` is used only in messages. An empty table
// is not an error here. *table is only written on success, *error only on
// failure; neither may be null.
bool ParseNumericTable(std::string_view content,
                       const std::string& path,
                       const std::vector<int>& allowed_columns,
                       NumericTable* table,
                       ParseError* error);

}  // namespace calib
