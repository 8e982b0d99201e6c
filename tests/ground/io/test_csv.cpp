// CSV reader: accepted forms and every rejection names file:line: reason.
#include <gtest/gtest.h>

#include <array>
#include <stdexcept>
#include <string>

#include "starcal/ground/io/csv.hpp"

namespace {

using starcal::ground::read_numeric_csv;
using starcal::ground::read_numeric_csv_text;

constexpr std::array<std::string_view, 2> kXY{"x_px", "y_px"};

std::string error_of(std::string_view text) {
  try {
    (void)read_numeric_csv_text(text, "campaign.csv", kXY);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Csv, ReadsCommentsBlankLinesBomCrlfAndColumnOrder) {
  const std::string text = "\xEF\xBB\xBF# comment\r\n\r\nextra,y_px,x_px\r\n1,2.5,3\r\n  # another\n7,-4e-3,+5\n";
  const auto c = read_numeric_csv_text(text, "t.csv", kXY);
  ASSERT_EQ(c.rows(), 2u);
  EXPECT_DOUBLE_EQ(c.columns[0][0], 3.0);
  EXPECT_DOUBLE_EQ(c.columns[1][0], 2.5);
  EXPECT_DOUBLE_EQ(c.columns[0][1], 5.0);
  EXPECT_DOUBLE_EQ(c.columns[1][1], -4e-3);
  EXPECT_EQ(c.line_numbers[0], 4u);
  EXPECT_EQ(c.line_numbers[1], 6u);
}

TEST(Csv, NonNumericNamesFileLineColumn) {
  EXPECT_EQ(error_of("x_px,y_px\n1,2\n3,abc\n"), "campaign.csv:3: column 'y_px': 'abc' is not a number");
}

TEST(Csv, RejectsTrailingJunkEmptyAndNonFinite) {
  EXPECT_NE(error_of("x_px,y_px\n1,2x\n").find("campaign.csv:2: column 'y_px': '2x' is not a number"), std::string::npos);
  EXPECT_NE(error_of("x_px,y_px\n1,\n").find("campaign.csv:2: column 'y_px': empty field"), std::string::npos);
  EXPECT_NE(error_of("x_px,y_px\nnan,1\n").find("campaign.csv:2: column 'x_px': 'nan' is not finite"), std::string::npos);
  EXPECT_NE(error_of("x_px,y_px\n1,inf\n").find("campaign.csv:2:"), std::string::npos);
  EXPECT_NE(error_of("x_px,y_px\n1,1e999\n").find("campaign.csv:2:"), std::string::npos);
  EXPECT_NE(error_of("x_px,y_px\n1 2,3\n").find("campaign.csv:2:"), std::string::npos);
}

TEST(Csv, RejectsMalformedStructure) {
  EXPECT_NE(error_of("").find("campaign.csv:1: empty file"), std::string::npos);
  EXPECT_NE(error_of("# only a comment\n").find("empty file"), std::string::npos);
  EXPECT_NE(error_of("x_px,y_px\n").find("campaign.csv:1: no data rows"), std::string::npos);
  EXPECT_NE(error_of("x_px,z\n1,2\n").find("campaign.csv:1: header lacks required column 'y_px'"), std::string::npos);
  EXPECT_NE(error_of("x_px,y_px,x_px\n1,2,3\n").find("more than once"), std::string::npos);
  EXPECT_NE(error_of("x_px,y_px\n1,2,3\n").find("campaign.csv:2: expected 2 fields"), std::string::npos);
  EXPECT_NE(error_of("x_px,y_px\n1\n").find("campaign.csv:2:"), std::string::npos);
}

TEST(Csv, MissingFileNamesThePath) {
  try {
    (void)read_numeric_csv("/nonexistent/dir/c.csv", kXY);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/c.csv:"), std::string::npos);
  }
}


TEST(Csv, HeaderNamesIgnoreCaseAndSurroundingBlanks) {
  const auto c = read_numeric_csv_text("  X_PX , y_Px \n1,2\n", "t.csv", kXY);
  ASSERT_EQ(c.rows(), 1u);
  EXPECT_DOUBLE_EQ(c.columns[0][0], 1.0);
  EXPECT_DOUBLE_EQ(c.columns[1][0], 2.0);
}

TEST(Csv, AnyDuplicatedHeaderNameIsRefusedWithItsName) {
  // Not only a required column: "note" twice is as ambiguous.
  EXPECT_NE(error_of("note,x_px,y_px,NOTE\n1,2,3,4\n").find("campaign.csv:1: header has column 'NOTE' more than once"),
            std::string::npos)
      << error_of("note,x_px,y_px,NOTE\n1,2,3,4\n");
  EXPECT_NE(error_of("x_px,y_px,X_px\n1,2,3\n").find("campaign.csv:1: header has column 'X_px' more than once"),
            std::string::npos);
}

TEST(Csv, MissingColumnEchoesTheHeaderAndTheNamesExpected) {
  const std::string e = error_of("# lab logger\r\nAZ,EL,X,Y\r\n1,2,3,4\r\n");
  EXPECT_NE(e.find("campaign.csv:2: header lacks required column 'x_px'"), std::string::npos) << e;
  EXPECT_NE(e.find("the header found is 'AZ,EL,X,Y'"), std::string::npos) << e;
  EXPECT_NE(e.find("the names expected are x_px, y_px"), std::string::npos) << e;
  EXPECT_NE(e.find("--columns"), std::string::npos) << e;
}

}  // namespace
