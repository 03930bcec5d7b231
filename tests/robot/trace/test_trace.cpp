// CSV primitives and the shared trace schema.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <sstream>
#include <type_traits>

#include "robot/trace/csv.hpp"
#include "robot/trace/trace_reader.hpp"
#include "robot/trace/trace_schema.hpp"

namespace tr = wabench::trace;
namespace ctl = wabench::controller;

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) fields.push_back(f);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

}  // namespace

TEST(Csv, DoublesReadBackBitIdentically) {
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<std::uint64_t> bits;
  int checked = 0;
  for (int k = 0; k < 20000; ++k) {
    const std::uint64_t b = bits(rng);
    double v;
    std::memcpy(&v, &b, sizeof v);
    if (!std::isfinite(v)) continue;
    std::string s;
    tr::append_double(s, v);
    const double back = std::strtod(s.c_str(), nullptr);
    ASSERT_EQ(std::memcmp(&back, &v, sizeof v), 0) << s;
    ++checked;
  }
  EXPECT_GT(checked, 19000);
  std::string s;
  tr::append_double(s, 0.1);
  EXPECT_EQ(s, "0.1");  // shortest form when it round-trips
}

// The fast formatter writes what std::to_chars writes, byte for byte: random bit patterns (every
// exponent), trace-like values, integers, powers of ten and their neighbours, the extremes.
TEST(Csv, DoublesAreWrittenAsStdToCharsWritesThem) {
  std::vector<double> values = {0.0,
                                -0.0,
                                std::numeric_limits<double>::min(),
                                std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::lowest(),
                                std::numeric_limits<double>::denorm_min(),
                                -std::numeric_limits<double>::denorm_min(),
                                std::numeric_limits<double>::epsilon()};
  std::mt19937_64 rng(7);
  for (int i = 0; i < 400000; ++i) {
    const std::uint64_t bits = rng();
    double v = 0.0;
    std::memcpy(&v, &bits, sizeof v);
    if (std::isfinite(v)) values.push_back(v);
  }
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 200000; ++i) values.push_back(unit(rng) * std::pow(10.0, i % 9 - 4));
  double t = 0.0;
  for (int i = 0; i < 20000; ++i) values.push_back(t += 0.002);  // a controller clock
  for (long i = -2000; i <= 2000; ++i) values.push_back(static_cast<double>(i * i * i));
  for (int p = -323; p <= 308; ++p) {
    const double v = std::pow(10.0, p);
    for (const double x : {v, std::nextafter(v, 0.0), std::nextafter(v, HUGE_VAL), 1.5 * v})
      values.push_back(x);
  }
  std::size_t mismatches = 0;
  std::string first_mismatch;
  for (const double v : values) {
    char expected[64];
    const auto end = std::to_chars(expected, expected + sizeof expected, v).ptr;
    const std::string want(expected, end);
    char tight[tr::kMaxDoubleChars];      // through a copy
    char roomy[tr::kDoubleScratchChars];  // in place
    for (const std::string& wrote :
         {std::string(tight, tr::format_double(tight, tight + sizeof tight, v)),
          std::string(roomy, tr::format_double(roomy, roomy + sizeof roomy, v))}) {
      if (want != wrote && mismatches++ == 0) first_mismatch = want + " vs " + wrote;
    }
  }
  EXPECT_EQ(mismatches, 0u) << "first: " << first_mismatch << " of " << values.size();
  char small[tr::kMaxDoubleChars - 1];
  EXPECT_EQ(tr::format_double(small, small + sizeof small, 1.0), small);  // too little room
}

TEST(Csv, NonFiniteIsAnEmptyField) {
  std::string s;
  tr::append_double(s, std::nan(""));
  tr::append_double(s, HUGE_VAL);
  EXPECT_EQ(s, "");
}

TEST(Csv, TextIsQuotedOnlyWhenNeeded) {
  std::string s;
  tr::append_text(s, "plain");
  s += ',';
  tr::append_text(s, "a,\"b\"");
  EXPECT_EQ(s, "plain,\"a,\"\"b\"\"\"");
}

TEST(Csv, FileHasHeaderAndWholeRows) {
  const std::string path = testing::TempDir() + "csv_test.csv";
  {
    tr::CsvFile f(path, {"a", "b"});
    f.write_row("1,2");
    // Flushed as it goes: readable before the file is closed.
    std::ifstream in(path);
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    EXPECT_EQ(header, "a,b");
    EXPECT_EQ(row, "1,2");
  }
  try {
    tr::CsvFile bad("/nonexistent-dir/x.csv", {"a"});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.csv"), std::string::npos);
  }
}

TEST(TraceSchema, NamesAreUniqueAndRowsMatchTheHeader) {
  const auto header = tr::trace_header();
  EXPECT_EQ(std::set<std::string>(header.begin(), header.end()).size(), header.size());
  ctl::ControllerInput in;
  in.tcp_pose_base << 0.1, 0.2, 0.3, 3.0, 0.0, 0.1;
  ctl::ControllerOutput out;
  out.diag.phase = ctl::Phase::kComWindow;
  out.diag.com.batch_m = ctl::Vec3(-0.085, 0.001, 0.0);
  std::string hw_row;
  tr::append_trace_row(hw_row, {&in, &out, nullptr, nullptr});
  const auto fields = split(hw_row);
  ASSERT_EQ(fields.size(), header.size());
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  EXPECT_EQ(fields[col("phase")], "com_window");
  EXPECT_EQ(fields[col("tcp_y_m")], "0.2");
  EXPECT_EQ(fields[col("com_batch_x_m")], "-0.085");
  EXPECT_EQ(fields[col("true_mass_kg")], "");  // no truth on hardware
  EXPECT_EQ(fields[col("speed_scaling")], "");

  tr::TraceTruth truth;
  truth.payload_mass_kg = 1.25;
  tr::RobotStatus robot;
  robot.speed_scaling = 0.5;
  std::string sim_row;
  tr::append_trace_row(sim_row, {&in, &out, &truth, &robot});
  const auto sim_fields = split(sim_row);
  ASSERT_EQ(sim_fields.size(), header.size());
  EXPECT_EQ(sim_fields[col("true_mass_kg")], "1.25");
  EXPECT_EQ(sim_fields[col("speed_scaling")], "0.5");
}

// The writer that keeps the last value's text gives the same bytes as append_trace_row, row by
// row, while values (numbers and integers) change, repeat, return, switch sign at zero and columns
// come and go.
TEST(TraceSchema, RowWriterWritesTheSameBytesAsAppendTraceRow) {
  ctl::ControllerInput in;
  ctl::ControllerOutput out;
  tr::TraceTruth truth;
  tr::RobotStatus robot;
  tr::TraceRowWriter writer;
  for (int k = 0; k < 8; ++k) {
    in.timestamp_s = 0.002 * k;                          // changes every row
    in.tcp_pose_base[0] = k < 4 ? 0.1 : 0.2;             // repeats, then changes
    in.tcp_pose_base[1] = k % 2 == 0 ? 0.0 : -0.0;       // equal values, other text
    out.diag.com.batch_m.x() = k == 5 ? 1e100 : -0.085;  // leaves and comes back
    truth.payload_mass_kg = 1.0 + (k > 2 ? 0.5 : 0.0);
    out.diag.layer = k / 3;       // an integer column that repeats, then changes
    const bool sim = k % 3 != 1;  // truth columns present or empty
    const tr::TraceSample sample{&in, &out, sim ? &truth : nullptr, k > 4 ? &robot : nullptr};
    std::string expected;
    tr::append_trace_row(expected, sample);
    expected += '\n';
    writer.append_row(sample);
    EXPECT_EQ(std::string(writer.block()), expected) << "row " << k;
    writer.clear_block();
  }
}

// The trace table of results/README.md is the schema's list, row for row and in file order:
// each column's name and description (the diagnostics' from controller/diagnostics.hpp).
TEST(TraceSchema, ResultsReadmeTableIsTheColumnList) {
  std::ifstream in(WABENCH_RESULTS_DIR "/README.md");
  ASSERT_TRUE(in) << "results/README.md missing";
  std::string line;
  while (std::getline(in, line) && line.rfind("## `trace.csv`", 0) != 0) {
  }
  std::vector<std::string> documented;
  bool table = false;
  while (std::getline(in, line) && line.rfind("## ", 0) != 0) {
    if (line.rfind("| `", 0) == 0) documented.push_back(line);
    if (table && line.rfind("|", 0) != 0) break;  // the table's end
    table = table || line.rfind("| `", 0) == 0;
  }
  std::string expected_table;
  std::vector<std::string> expected;
  for (const auto& c : tr::trace_columns()) {
    std::string description;
    for (const char ch : c.description) {
      if (ch == '|') description += '\\';  // a literal bar in a markdown cell
      description += ch;
    }
    expected.push_back("| `" + c.name + "` | " + description + " |");
    expected_table += expected.back() + "\n";
  }
  EXPECT_EQ(documented, expected) << "results/README.md's trace table should read:\n"
                                  << expected_table;
}

namespace {

// Gives every field of a record's list a value of its own, or compares two records field by
// field (the lists in controller/diagnostics.hpp).
struct Fill {
  ctl::ControllerDiagnostics& d;
  double next = 1.0;
  template <typename Access, typename Record, typename T>
  void field(Access access, T Record::*member) {
    T& f = access(d).*member;
    if constexpr (std::is_same_v<T, ctl::Vec3>)
      f = ctl::Vec3(next, next + 0.5, next + 0.25);
    else if constexpr (std::is_same_v<T, double>)
      f = next + 0.125;
    else if constexpr (std::is_same_v<T, bool>)
      f = true;
    else if constexpr (std::is_same_v<T, ctl::Phase>)
      f = ctl::Phase::kPlace;
    else
      f = static_cast<T>(next);
    // The rank's range is 0-3 (the reader refuses more).
    if constexpr (std::is_same_v<Record, ctl::ComDiagnostics> && std::is_same_v<T, int>)
      if (member == &ctl::ComDiagnostics::rank) f = 2;
    next += 1.0;
  }
};

template <typename F>
void each_field(F&& f) {
  using D = ctl::ControllerDiagnostics;
  auto top = [&f](const char*, auto member, const char*, const char*, auto...) {
    f([](D& d) -> D& { return d; }, member);
  };
  visit(top, ctl::Fields<D>{});
  auto records = [&f](auto record, auto fields) {
    auto in_record = [&f, record](const char*, auto member, const char*, const char*, auto...) {
      f(
          [record](D & d) -> auto& { return d.*record; }, member);
    };
    visit(in_record, fields);
  };
  ctl::visit_records(records);
}

}  // namespace

// Every diagnostics field the trace holds reads back bit for bit; the two it leaves out are the
// runner's cycle counts.
TEST(TraceSchema, DiagnosticsReadBackThroughTheirFieldLists) {
  ctl::ControllerInput in;
  ctl::ControllerOutput out;
  Fill fill{out.diag};
  each_field([&fill](auto access, auto member) { fill.field(access, member); });
  std::string row;
  tr::append_trace_row(row, {&in, &out, nullptr, nullptr});
  const std::string text = tr::join_csv_line(tr::trace_header()) + "\n" + row + "\n";
  tr::TraceReader reader(text, "test");
  ASSERT_TRUE(reader.next());
  ctl::ControllerOutput back = reader.output();
  back.diag.periods_this_step = out.diag.periods_this_step;  // not traced
  back.diag.missed_periods = out.diag.missed_periods;
  int fields = 0;
  each_field([&](auto access, auto member) {
    EXPECT_EQ(access(back.diag).*member, access(out.diag).*member) << "field " << fields;
    ++fields;
  });
  EXPECT_EQ(fields, 7 + 4 + 5 + 5 + 11 + 1 + 6 + 5 + 4 + 5);
}

TEST(Csv, ReadBackDropsTornAndMalformedRows) {
  const std::string path = testing::TempDir() + "csv_read_test.csv";
  {
    std::ofstream out(path);
    out << "index,status,value\n0,ok,1.5\n1,\"a,b\",\n2,ok\n3,ok,2";  // row 2 short, row 3 torn
  }
  const auto t = tr::read_csv(path);
  ASSERT_EQ(t.header.size(), 3u);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1][1], "a,b");
  EXPECT_EQ(t.rows[1][2], "");
  EXPECT_EQ(t.dropped_rows, 2);
  EXPECT_EQ(t.column("value"), 2u);
  EXPECT_EQ(tr::join_csv_line(t.rows[1]), "1,\"a,b\",");
  EXPECT_THROW(tr::read_csv("/nonexistent.csv"), std::runtime_error);
}

// A robot trace's missed packages are data: counted and located, not refused; a gap above
// kMaxTraceGap_s and a timestamp that does not increase are refused naming the line. CRLF line
// ends read as LF.
TEST(TraceReader, CountsGapsRefusesLongOnesAndReadsCrlf) {
  const auto trace_text = [](const std::vector<double>& stamps, const char* eol) {
    std::string text = tr::join_csv_line(tr::trace_header()) + eol;
    ctl::ControllerInput in;
    ctl::ControllerOutput out;
    for (const double t : stamps) {
      in.timestamp_s = t;
      out.diag.time_s = t;
      std::string row;
      tr::append_trace_row(row, {&in, &out, nullptr, nullptr});
      text += row + eol;
    }
    return text;
  };
  std::vector<double> stamps;
  for (int k = 1; k <= 50; ++k)
    if (k != 20 && k != 30 && k != 31) stamps.push_back(0.002 * k);  // 2 gaps, 4 and 6 ms
  const std::string crlf = trace_text(stamps, "\r\n");
  tr::TraceReader reader(crlf, "crlf");
  EXPECT_EQ(reader.read_to_end(), stamps.size());
  EXPECT_EQ(reader.gaps().count, 2);
  EXPECT_NEAR(reader.gaps().largest_s, 0.006, 1e-12);
  EXPECT_EQ(reader.gaps().largest_line, 30);  // header, 28 rows, then the row after the gap
  EXPECT_NEAR(reader.gaps().period_s, 0.002, 1e-12);
  const auto refused = [&](std::vector<double> s) {
    try {
      const std::string text = trace_text(s, "\n");
      tr::TraceReader(text, "t").read_to_end();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refused({0.002, 0.004, 1.5}).find("t line 4, column timestamp_s: a gap of"),
            std::string::npos);
  EXPECT_NE(refused({0.002, 0.004, 0.004}).find("expected increasing timestamps"),
            std::string::npos);
}
