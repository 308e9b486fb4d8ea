// The one CSV reader (io/csv_reader): line 1 is the header, blank lines and CRLF ends are taken
// alike by every file it reads, a damaged line is split no further than it needs to be refused,
// and a refusal names the file, the line and what was expected.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "io/csv_reader.hpp"
#include "support/refusal.hpp"

namespace talus::io {
namespace {

// Whether `text` holds `part`, with both in the failure message.
::testing::AssertionResult Holds(const std::string& text, std::string_view part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not hold '" << part << "'";
}

std::string refusal(std::string_view text, const std::string& file) {
  try {
    parse_csv_table(text, file);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(CsvReader, WalksLinesAfterTheHeaderSkippingBlankOnes) {
  const std::string text = std::string("\xEF\xBB\xBF") + "a,b\r\n1,2\n\n  \t\r\n3,4";  // a BOM first
  CsvReader in(text, "f.csv");
  EXPECT_FALSE(in.empty());
  EXPECT_EQ(in.header(), "a,b");
  EXPECT_EQ(in.line_number(), 1u);
  ASSERT_TRUE(in.next_line());
  EXPECT_EQ(in.line(), "1,2");
  EXPECT_EQ(in.line_number(), 2u);
  ASSERT_TRUE(in.next_line());
  EXPECT_EQ(in.line(), "3,4");
  EXPECT_EQ(in.line_number(), 5u);
  EXPECT_FALSE(in.next_line());

  const CsvReader none("", "empty.csv");
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(none.header(), "");
}

TEST(CsvReader, SplitsNoFurtherThanItMustAndParsesWholeCells) {
  EXPECT_EQ(split_csv_line("a,,b", 10), (std::vector<std::string_view>{"a", "", "b"}));
  EXPECT_EQ(split_csv_line("", 10), (std::vector<std::string_view>{""}));
  // A line of a million commas, asked for at most 3 cells: 3 cells, the last the rest.
  const std::string commas(1'000'000, ',');
  const auto cells = split_csv_line(commas, 3);
  ASSERT_EQ(cells.size(), 3u);
  EXPECT_EQ(cells[2].size(), commas.size() - 2);

  EXPECT_EQ(trim_cell(" \t1.5 \t"), "1.5");
  double x = 0;
  EXPECT_TRUE(parse_cell("+1.5e-3", x));
  EXPECT_EQ(x, 1.5e-3);
  EXPECT_TRUE(parse_cell("nan", x));
  EXPECT_TRUE(std::isnan(x));
  EXPECT_FALSE(parse_cell("1.5x", x));
  EXPECT_FALSE(parse_cell("", x));
  EXPECT_FALSE(parse_cell("+", x));
  std::uint32_t id = 0;
  EXPECT_TRUE(parse_cell("42", id));
  EXPECT_EQ(id, 42u);
  EXPECT_FALSE(parse_cell("-1", id));
  EXPECT_FALSE(parse_cell("4294967296", id));  // out of range
}

TEST(CsvReader, TableReadsNumbersAndAnythingElseAsNone) {
  const CsvTable t = parse_csv_table("stage,time_s,x\r\nfill,0,\nflow, 0.5 ,nan\n\nflow,1,2\n", "ts.csv");
  ASSERT_EQ(t.cols, (std::vector<std::string>{"stage", "time_s", "x"}));
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.column("time_s"), (std::vector<double>{0, 0.5, 1}));
  EXPECT_TRUE(std::isnan(t.column("stage")[0]));
  EXPECT_TRUE(std::isnan(t.column("x")[0]));
  EXPECT_EQ(t.column("x")[2], 2);
  const auto absent = t.column("y");
  ASSERT_EQ(absent.size(), 3u);
  EXPECT_TRUE(std::isnan(absent[1]));
  EXPECT_TRUE(parse_csv_table("", "empty.csv").cols.empty());
}

TEST(CsvReader, RefusesAMalformedFileNamingFileLineAndWhatWasExpected) {
  const std::string more = refusal("a,b\n1,2\n\n1,2,3\n", "runs/x/timeseries.csv");
  EXPECT_TRUE(Holds(more, "runs/x/timeseries.csv: line 4:"));
  EXPECT_TRUE(Holds(more, "more values than the header's 2 columns"));
  EXPECT_TRUE(Holds(more, "(expected one cell a column)"));

  const std::string fewer = refusal("a,b,c\r\n1,2,3\r\n1\r\n", "d.csv");
  EXPECT_TRUE(Holds(fewer, "d.csv: line 3: 1 values where the header has 3 columns"));
  EXPECT_TRUE(Holds(fewer, "(expected one cell a column)"));

  CsvReader in("h\nrow\n", "mine.csv");
  ASSERT_TRUE(in.next_line());
  EXPECT_EQ(talus::test_support::refusal_of<InputError>([&] { in.refuse("something odd", "something else"); },
                                                        "refuse returned"),
            "mine.csv: line 2: something odd (expected something else)");
}

}  // namespace
}  // namespace talus::io
