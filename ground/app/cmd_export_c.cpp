// starcal export-c T.bin --out table.h --symbol NAME [--source table.c]
//                [--section SECTION] [--align N] [--scalar KIND]: the table,
// validated by the runtime the firmware loads it with, as C
// for firmware builds, linkable from any number of C and C++ translation
// units with exactly one copy of the bytes. The header always only DECLARES
//   extern const uint8_t NAME[NAME_LEN];  extern const size_t NAME_size;
// (with extern "C" guards); the one definition is either the separate source
// file (--source) or, without it, a block of the header compiled only where
// NAME_IMPLEMENTATION is defined (in exactly one translation unit).
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "command.hpp"
#include "scalar_option.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/table/table_report.hpp"

namespace {

constexpr std::size_t kMaxSymbolLength = 47;  // + "_IMPLEMENTATION" stays within C's 63 significant characters
constexpr unsigned long kMaxAlign = 65536;

bool one_of(std::string_view s, std::initializer_list<std::string_view> words) {
  for (std::string_view w : words) {
    if (s == w) return true;
  }
  return false;
}

/// Empty unless `s` falls under a family of names the C standard library
/// defines or reserves (<stdint.h> limits and constant macros, <errno.h>,
/// <signal.h>, <locale.h>, <inttypes.h>, and the function prefixes C
/// reserves for future library use); else which.
std::string reserved_library_pattern(std::string_view s) {
  auto upper_or_digit = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'); };
  auto lower = [](char c) { return c >= 'a' && c <= 'z'; };
  auto starts = [&](std::string_view p) { return s.size() > p.size() && s.substr(0, p.size()) == p; };
  auto ends = [&](std::string_view p) { return s.size() > p.size() && s.substr(s.size() - p.size()) == p; };
  if ((starts("INT") || starts("UINT")) && (ends("_MAX") || ends("_MIN") || ends("_C"))) {
    return "it is a <stdint.h> limit or constant macro (INT8_MAX, UINT8_MAX, INT64_C, ...)";
  }
  if (s.size() >= 2 && s[0] == 'E' && upper_or_digit(s[1])) return "names E followed by a capital or digit are <errno.h>'s";
  if (starts("SIG") && (upper_or_digit(s[3]) || s[3] == '_')) return "names SIG... are <signal.h>'s";
  if (starts("LC_") && upper_or_digit(s[3])) return "names LC_... are <locale.h>'s";
  if ((starts("PRI") || starts("SCN")) && (lower(s[3]) || s[3] == 'X')) return "names PRI.../SCN... are <inttypes.h>'s";
  for (std::string_view p : {"str", "mem", "wcs", "is", "to"}) {
    if (starts(p) && lower(s[p.size()])) {
      return "names " + std::string(p) + " followed by a lower-case letter are reserved for the C library";
    }
  }
  return "";
}

/// Empty when `s` can name the array in C and C++ alike; else why not.
std::string symbol_problem(std::string_view s) {
  auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  if (s.empty()) return "it is empty";
  if (s.size() > kMaxSymbolLength) return "it is longer than " + std::to_string(kMaxSymbolLength) + " characters";
  if (!alpha(s[0])) return "a C identifier starts with a letter or '_'";
  for (char c : s) {
    if (!alpha(c) && !(c >= '0' && c <= '9')) return std::string("'") + c + "' is not allowed in a C identifier";
  }
  if (one_of(s, {"auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else", "enum",
                 "extern", "float", "for", "goto", "if", "inline", "int", "long", "register", "restrict", "return",
                 "short", "signed", "sizeof", "static", "struct", "switch", "typedef", "union", "unsigned", "void",
                 "volatile", "while", "bool", "true", "false", "nullptr", "constexpr", "static_assert", "thread_local",
                 "alignas", "alignof", "typeof", "typeof_unqual"})) {
    return "it is a C keyword";
  }
  if (one_of(s, {"and", "and_eq", "asm", "bitand", "bitor", "catch", "char8_t", "char16_t", "char32_t", "class",
                 "compl", "concept", "consteval", "constinit", "const_cast", "co_await", "co_return", "co_yield",
                 "decltype", "delete", "dynamic_cast", "explicit", "export", "friend", "mutable", "namespace", "new",
                 "noexcept", "not", "not_eq", "operator", "or", "or_eq", "private", "protected", "public",
                 "reinterpret_cast", "requires", "static_cast", "template", "this", "throw", "try", "typeid",
                 "typename", "using", "virtual", "wchar_t", "xor", "xor_eq"})) {
    return "it is a C++ keyword";
  }
  if (one_of(s, {"NULL", "EOF", "BUFSIZ", "FILE", "offsetof", "errno", "assert", "setjmp", "va_arg", "va_start",
                 "va_end", "va_copy", "va_list", "CHAR_BIT", "SIZE_MAX", "INT_MAX", "INT_MIN", "UINT_MAX", "LONG_MAX",
                 "LONG_MIN", "ULONG_MAX", "EXIT_SUCCESS", "EXIT_FAILURE", "RAND_MAX", "main", "std"})) {
    return "it is a standard C macro or name";
  }
  if (one_of(s, {"stdin", "stdout", "stderr", "printf", "fprintf", "sprintf", "snprintf", "puts", "putchar", "getchar",
                 "fopen", "fclose", "fread", "fwrite", "fflush", "fseek", "ftell", "remove", "rename", "malloc",
                 "calloc", "realloc", "free", "exit", "abort", "atexit", "abs", "labs", "div", "rand", "srand", "qsort",
                 "bsearch", "atoi", "atol", "atof", "strtol", "strtoul", "strtod", "getenv", "system", "time", "clock",
                 "signal", "raise", "longjmp", "sin", "cos", "tan", "sqrt", "pow", "exp", "log", "floor", "ceil",
                 "round", "fabs", "fmod", "offsetof", "alignof", "static_assert", "bool", "complex", "imaginary",
                 "I", "NDEBUG", "INFINITY", "NAN", "HUGE_VAL", "PTRDIFF_MAX", "PTRDIFF_MIN", "WCHAR_MAX", "WCHAR_MIN",
                 "SCHAR_MAX", "SCHAR_MIN", "UCHAR_MAX", "CHAR_MAX", "CHAR_MIN", "SHRT_MAX", "SHRT_MIN", "USHRT_MAX",
                 "LLONG_MAX", "LLONG_MIN", "ULLONG_MAX", "FLT_MAX", "DBL_MAX", "FLT_EPSILON", "DBL_EPSILON",
                 "SEEK_SET", "SEEK_CUR", "SEEK_END", "FOPEN_MAX", "FILENAME_MAX", "TMP_MAX", "CLOCKS_PER_SEC",
                 "MB_CUR_MAX"})) {
    return "it is a C standard library name or macro";
  }
  if (const std::string why = reserved_library_pattern(s); !why.empty()) return why;
  if (s.size() >= 2 && s.substr(s.size() - 2) == "_t") {
    return "names ending in _t are the standard's types (uint8_t, size_t, ...)";
  }
  if (s[0] == '_') return "names starting with '_' are reserved for the compiler and C library";
  if (s.find("__") != std::string_view::npos) return "names containing '__' are reserved in C++";
  return "";
}

/// Empty when `s` is a plain ELF section name; else why not.
std::string section_problem(std::string_view s) {
  if (s.empty()) return "it is empty";
  if (s.size() > 64) return "it is longer than 64 characters";
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '.' || c == '$' || c == '-';
    if (!ok) return std::string("'") + c + "' is not allowed (letters, digits, '_', '.', '$', '-')";
  }
  // Sections the toolchain gives a meaning: code, start-up and exit hooks
  // (the array's bytes would be executed or called as function pointers),
  // zero-filled or thread-local storage, and the linker's own tables.
  for (std::string_view root : {".text", ".init", ".fini", ".preinit_array", ".init_array", ".fini_array", ".ctors",
                                ".dtors", ".plt", ".got", ".dynamic", ".interp", ".bss", ".sbss", ".tbss", ".tdata",
                                ".eh_frame", ".eh_frame_hdr", ".gcc_except_table", ".jcr", ".note", ".debug",
                                ".symtab", ".strtab", ".shstrtab", ".rel", ".rela", ".dynsym", ".dynstr", ".hash",
                                ".gnu", ".vectors", ".isr_vector", ".stack", ".heap", ".noinit"}) {
    if (s == root || (s.size() > root.size() && s.substr(0, root.size()) == root &&
                      (s[root.size()] == '.' || s[root.size()] == '_' || s[root.size()] == '$'))) {
      return "the toolchain gives " + std::string(root) +
             "* a meaning (code, start-up or exit hooks, zero-filled, thread-local or linker data): put a table in "
             "a read-only data section such as .rodata.starcal";
    }
  }
  return "";
}

/// `name` as it can stand in a // comment of the generated C: control
/// characters and backslashes (a trailing one would continue the comment
/// onto the next line) become '?'.
std::string comment_text(std::string_view name) {
  std::string s(name);
  for (std::size_t i = 0; i < s.size(); ++i) {
    char& c = s[i];
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f || c == '\\') c = '?';
    // The header's comments are C89 block comments: "*/" or "/*" in a name would end or nest one.
    if ((c == '*' && i + 1 < s.size() && s[i + 1] == '/') || (c == '/' && i + 1 < s.size() && s[i + 1] == '*')) c = '?';
  }
  return s;
}

/// Empty when the header's file name can be written in #include "..." of the
/// source file; else why not.
std::string include_name_problem(std::string_view name) {
  for (char c : name) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return "it holds a control character";
    if (c == '"' || c == '\\') return std::string("'") + c + "' cannot stand in an #include \"...\" line";
  }
  return "";
}

/// The alignment, or 0 when `s` is not a power of two in [1, kMaxAlign].
unsigned long parse_align(const std::string& s) {
  if (s.empty() || s.size() > 6) return 0;
  unsigned long v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return 0;
    v = v * 10u + static_cast<unsigned long>(c - '0');
  }
  if (v == 0 || v > kMaxAlign || (v & (v - 1u)) != 0) return 0;
  return v;
}

struct Placement {
  unsigned long align = 8;
  bool align_given = false;
  std::string section;
};

/// The one definition of the array and its size, for C and C++ (extern "C"
/// linkage from the header's declarations).
std::string definition(const std::string& n, const starcal::common::TableHeader& h,
                       const std::uint8_t* bytes, const Placement& p) {
  const std::string a = std::to_string(p.align);
  std::string gnu = "__attribute__((aligned(" + a + ")";
  if (!p.section.empty()) gnu += ", section(\"" + p.section + "\")";
  gnu += "))";
  std::string s;
  s += "#if defined(__GNUC__) || defined(__clang__)\n#define " + n + "_PLACEMENT " + gnu + "\n";
  if (p.section.empty()) {
    s += "#elif defined(__cplusplus) && __cplusplus >= 201103L\n#define " + n + "_PLACEMENT alignas(" + a + ")\n";
    s += "#elif defined(__STDC_VERSION__) && __STDC_VERSION__ >= 201112L\n#define " + n + "_PLACEMENT _Alignas(" + a +
         ")\n";
  }
  if (p.align_given || !p.section.empty()) {
    s += "#else\n#error \"" + n + ": --section and --align need GCC or Clang (or C11/C++11 for --align alone)\"\n";
  } else {
    s += "#else\n#define " + n + "_PLACEMENT /* the runtime reads the table byte by byte */\n";
  }
  s += "#endif\n#ifdef __cplusplus\nextern \"C\" {\n#endif\n";
  s += n + "_PLACEMENT const uint8_t " + n + "[" + n + "_LEN] = {\n";
  char cell[8];
  for (std::size_t k = 0; k < h.total_size; ++k) {
    if (k % 16 == 0) s += "  ";
    std::snprintf(cell, sizeof cell, "0x%02x,", bytes[k]);
    s += cell;
    s += (k % 16 == 15 || k + 1 == h.total_size) ? "\n" : "";
  }
  s += "};\nconst size_t " + n + "_size = " + n + "_LEN;\n";
  s += "#ifdef __cplusplus\n}  /* extern \"C\" */\n#endif\n#undef " + n + "_PLACEMENT\n";
  return s;
}

/// The macros that let a firmware build check at compile time that its
/// store holds this table (C89 and later, C++98 and later).
std::string capacity_macros(const std::string& n, const starcal::common::TableHeader& h) {
  std::string s = "#define " + n + "_NX " + std::to_string(h.nx) + "u  /* mesh nodes along x */\n";
  s += "#define " + n + "_NY " + std::to_string(h.ny) + "u  /* mesh nodes along y */\n";
  s += "#define " + n + "_KIND " + std::to_string(unsigned{h.kind}) +
       "  /* scalar kind: 1 f64, 2 f32, 3 fixed (the starcal_<scalar>_ functions) */\n\n";
  s += "/* Nonzero when a store of max_nx x max_ny nodes holds this table (C: both are\n";
  s += " * STARCAL_C_CAPACITY; C++: the MaxNx, MaxNy of TableStore<Scalar, MaxNx, MaxNy>). */\n";
  s += "#define " + n + "_FITS(max_nx, max_ny) ((max_nx) >= " + n + "_NX && (max_ny) >= " + n + "_NY)\n";
  s += "/* A file-scope declaration that stops the build when the store is too small:\n";
  s += " *   " + n + "_REQUIRE_CAPACITY(STARCAL_C_CAPACITY, STARCAL_C_CAPACITY);\n";
  s += " * (once per translation unit; after starcal/flight/starcal.h for the C macro). */\n";
  s += "#if defined(__cplusplus) && __cplusplus >= 201103L\n";
  s += "#define " + n + "_REQUIRE_CAPACITY(max_nx, max_ny) \\\n  static_assert(" + n +
       "_FITS(max_nx, max_ny), \"" + n + ": the table's mesh exceeds the store capacity\")\n";
  s += "#elif defined(__STDC_VERSION__) && __STDC_VERSION__ >= 201112L\n";
  s += "#define " + n + "_REQUIRE_CAPACITY(max_nx, max_ny) \\\n  _Static_assert(" + n +
       "_FITS(max_nx, max_ny), \"" + n + ": the table's mesh exceeds the store capacity\")\n";
  s += "#else /* C89, C99: an array of negative size names the problem */\n";
  s += "#define " + n + "_REQUIRE_CAPACITY(max_nx, max_ny) \\\n  typedef char " + n +
       "_mesh_exceeds_the_store_capacity[" + n + "_FITS(max_nx, max_ny) ? 1 : -1]\n";
  s += "#endif\n\n";
  return s;
}

std::string header(const std::string& n, const starcal::common::TableHeader& h, const std::string& source_name) {
  std::string guard = "STARCAL_TABLE_" + n + "_H";
  for (char& c : guard) c = (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c;
  char line[512];
  // C89 comments only: the header is valid C89 (-std=c89 -pedantic).
  std::string s = "/* Generated by `starcal export-c` (do not edit).\n";
  std::snprintf(line, sizeof line,
                " * starcal coefficient table: format version %u, scalar kind %s, mesh %u x %u nodes (%u cells),\n"
                " * detector %u x %u px, %" PRIu32 " bytes, CRC-32 0x%08" PRIX32 ".\n",
                unsigned{h.version}, starcal::ground::scalar_kind_name(h.kind).c_str(), unsigned{h.nx}, unsigned{h.ny},
                unsigned((h.nx - 1u) * (h.ny - 1u)), unsigned{h.detector_width}, unsigned{h.detector_height},
                h.total_size, h.stored_crc);
  s += line;
  if (source_name.empty()) {
    s += " * Declares " + n + "; define " + n + "_IMPLEMENTATION before including this header in exactly\n";
    s += " * one translation unit of the program (C or C++) to define it there, once.\n";
  } else {
    s += " * Declares " + n + "; its one definition is " + comment_text(source_name) + " (compile and link it once).\n";
  }
  s += " * C++: starcal::flight::TableStore<...>::load_and_activate(" + n + ", " + n + "_size);\n";
  s += " * C:   starcal_<scalar>_load(&store, " + n + ", " + n + "_size) (starcal/flight/starcal.h). */\n";
  s += "#ifndef " + guard + "\n#define " + guard + "\n\n#include <stddef.h>\n#include <stdint.h>\n\n";
  std::snprintf(line, sizeof line, "#define %s_LEN %" PRIu32 "u\n#define %s_CRC32 0x%08" PRIX32 "u\n", n.c_str(),
                h.total_size, n.c_str(), h.stored_crc);
  s += line;
  s += capacity_macros(n, h);
  s += "#ifdef __cplusplus\nextern \"C\" {\n#endif\n";
  s += "extern const uint8_t " + n + "[" + n + "_LEN];\nextern const size_t " + n + "_size;\n";
  s += "#ifdef __cplusplus\n}  /* extern \"C\" */\n#endif\n\n#endif  /* " + guard + " */\n";
  return s;
}

/// The decoder's verdict in the runtime the firmware loads the table with:
/// `scalar` when given (a table of one kind may be loaded by a runtime of
/// another, e.g. an f64 table by fixed point, whose premises are narrower),
/// else the table's own kind's runtime.
starcal::common::TableStatus verdict_for(const starcal::ground::TableCheck& check, const std::string& scalar) {
  if (scalar.empty()) return check.status;
  switch (starcal::app::scalar_kind(scalar)) {
    case starcal::common::ScalarKind::kF32: return check.as_f32;
    case starcal::common::ScalarKind::kFixed: return check.as_fixed;
    default: return check.as_f64;
  }
}

void export_c(const std::string& path, const std::string& out, const std::string& symbol, const std::string& source,
              const Placement& p, const std::string& scalar) {
  if (const std::string why = symbol_problem(symbol); !why.empty()) {
    throw starcal::app::CommandError("--symbol '" + symbol + "' is not usable: " + why);
  }
  if (!p.section.empty()) {
    if (const std::string why = section_problem(p.section); !why.empty()) {
      throw starcal::app::CommandError("--section '" + p.section + "' is not usable: " + why);
    }
  }
  const starcal::ground::FileRole inputs[] = {{path, "table"}};
  std::vector<starcal::ground::FileRole> outputs{{out, "C header"}};
  if (!source.empty()) outputs.push_back({source, "C source"});
  // Before reading: neither output may be the table, the other output or a special file.
  starcal::ground::StagedOutputs staged(inputs, outputs);  // header and source appear together or not at all
  const auto bytes = starcal::ground::read_table_file(path);
  const auto check = starcal::ground::check_table(bytes);
  if (check.status != starcal::common::TableStatus::kOk) {
    throw std::runtime_error(path + ": bad table: " + starcal::common::table_status_name(check.status));
  }
  if (const auto st = verdict_for(check, scalar); st != starcal::common::TableStatus::kOk) {
    throw std::runtime_error(path + ": the " + scalar + " runtime (--scalar " + scalar + ") refuses this table: " +
                             starcal::common::table_status_name(st) + "; nothing written");
  }
  starcal::common::TableHeader h;
  (void)starcal::common::parse_table_header(bytes.data(), bytes.size(), h);
  const std::string header_name = std::filesystem::path(out).filename().string();
  if (!source.empty()) {
    if (const std::string why = include_name_problem(header_name); !why.empty()) {
      throw starcal::app::CommandError(out + ": the header's file name is not usable: " + why);
    }
  }
  const std::string def = definition(symbol, h, bytes.data(), p);
  if (source.empty()) {
    std::string s = header(symbol, h, "");
    s += "\n#if defined(" + symbol + "_IMPLEMENTATION) && !defined(" + symbol + "_DEFINED)\n";
    s += "#define " + symbol + "_DEFINED\n" + def + "#endif  /* " + symbol + "_IMPLEMENTATION */\n";
    staged.stage(out, std::string_view(s));
  } else {
    staged.stage(out, std::string_view(header(symbol, h, std::filesystem::path(source).filename().string())));
    std::string s = "/* Generated by `starcal export-c` (do not edit): the one definition of " + symbol + ". */\n";
    s += "#include \"" + header_name + "\"\n\n" + def;
    staged.stage(source, std::string_view(s));
  }
  staged.commit();
}

constexpr const char* kFooter = R"(Output
  The header declares, with extern "C" guards, for C and C++ alike:
    extern const uint8_t NAME[NAME_LEN];   extern const size_t NAME_size;
  plus the macros NAME_LEN (bytes), NAME_CRC32, NAME_NX, NAME_NY (mesh nodes),
  NAME_KIND (1 f64, 2 f32, 3 fixed), NAME_FITS(max_nx, max_ny) and
  NAME_REQUIRE_CAPACITY(max_nx, max_ny), a declaration that stops the build
  when the firmware's store is smaller than the table. The header is C89
  (no // comments). Any number of C and C++
  translation units may include it; the program holds one copy of the bytes:
    --source table.c   the definition goes to table.c (it includes the header by
                       its file name): compile and link table.c once.
    without --source   single-header form: the definition is in the header,
                       compiled only where NAME_IMPLEMENTATION is defined, i.e.
                         #define NAME_IMPLEMENTATION
                         #include "table.h"
                       in exactly one translation unit.
Runtime
  --scalar KIND      the runtime the firmware loads the table with: f64, f32 or
                     fixed. A table of one kind can be loaded by a runtime of
                     another; the table is checked by that runtime's decoder
                     and refused (nothing written) if it would not load, e.g.
                     an f64 table of a detector wider than fixed point's 8192 px.
                     Default: the runtime of the table's own kind.
Placement
  --section SECTION  puts the array in that linker section (GCC/Clang
                     __attribute__((section)); letters, digits, _ . $ -).
  --align N          aligns it to N bytes: a power of two, 1 to 65536 (default
                     8). The runtime reads the table byte by byte, so any value
                     works for it; larger ones serve DMA, word-wise CRC units,
                     MPU regions or flash pages.
NAME must be a C identifier of at most 47 characters that is no C or C++
keyword, no standard library name, macro or type (NULL, stdin, printf,
UINT8_MAX, uint8_t, size_t, ...), in no family the C library reserves (str...,
mem..., is..., to..., E..., SIG..., INT..._MAX) and no reserved name (leading
'_', '__'). SECTION must not be one the toolchain gives a meaning (.text*,
.init*, .fini*, .init_array*, .ctors*, .bss*, .tdata*, .got*, ...).)";

}  // namespace

void starcal::app::add_export_c_command(CLI::App& app) {
  auto* sub = app.add_subcommand("export-c", "Write a packed table as C: a header (and optionally a source file)");
  auto path = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto symbol = std::make_shared<std::string>();
  auto source = std::make_shared<std::string>();
  auto section = std::make_shared<std::string>();
  auto align = std::make_shared<std::string>();
  auto scalar = std::make_shared<std::string>();
  sub->add_option("table", *path, "packed coefficient table")->required();
  sub->add_option("--out", *out, "header to write (declarations)")->required();
  sub->add_option("--symbol", *symbol, "C identifier of the array")->required();
  sub->add_option("--source", *source, "C source to write with the one definition (else: single-header form)");
  auto* section_opt = sub->add_option("--section", *section, "linker section of the array");
  auto* align_opt = sub->add_option("--align", *align, "alignment of the array in bytes (power of two, default 8)");
  add_scalar_option(sub, *scalar,
                    "the firmware's runtime (f64|f32|fixed): the table must load in it (default: its own kind's)");
  sub->footer(kFooter);
  sub->callback([=] {
    Placement p;
    if (align_opt->count() > 0) {
      p.align = parse_align(*align);
      p.align_given = true;
      if (p.align == 0) {
        throw starcal::app::CommandError("--align '" + *align + "' is not usable: give a power of two from 1 to " +
                                         std::to_string(kMaxAlign));
      }
    }
    p.section = *section;
    if (section_opt->count() > 0 && section->empty()) {
      throw starcal::app::CommandError("--section '' is not usable: it is empty");
    }
    export_c(*path, *out, *symbol, *source, p, *scalar);
  });
}
