#pragma once
/// @file Number formatting and one table model written as HTML, Markdown or
/// fixed-width text, for the evaluation report.

#include <string>
#include <utility>
#include <vector>

namespace stowsim::eval::internal {

/// `v` with `digits` decimals; "—" when not finite.
std::string Fixed(double v, int digits = 2);
/// `v` with a sign and 2 decimals ("+0.25"); "—" when not finite.
std::string Signed(double v);
/// A CSV cell: 6 decimals; empty when not finite.
std::string Csv(double v);
/// `s` with <, >, & and " escaped for HTML.
std::string Escape(const std::string& s);

/// A table with one row of column groups above the column names.
struct Table {
  std::vector<std::pair<std::string, int>> groups;  ///< label, span
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
};

/// An HTML <table>; the first cell of each row is its header.
std::string HtmlTable(const Table& t);
/// A GitHub Markdown table; group labels prefix the column names. In cells a
/// "|" is escaped and a line break becomes a space.
std::string MarkdownTable(const Table& t);
/// Fixed-width text (widths in UTF-8 code points), first column left-aligned.
std::string TextTable(const Table& t);

}  // namespace stowsim::eval::internal
