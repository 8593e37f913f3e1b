#include "eval/internal/report_format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace stowsim::eval::internal {

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "—";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Signed(double v) {
  if (!std::isfinite(v)) return "—";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%+.2f", v);
  return buf;
}

std::string Csv(double v) { return std::isfinite(v) ? Fixed(v, 6) : ""; }

std::string HtmlTable(const Table& t) {
  std::ostringstream o;
  o << "<table>\n<thead>\n";
  if (!t.groups.empty()) {
    o << "<tr>";
    for (const auto& [label, span] : t.groups) {
      o << "<th colspan=\"" << span << "\" class=\"group\">" << Escape(label) << "</th>";
    }
    o << "</tr>\n";
  }
  o << "<tr>";
  for (const std::string& c : t.columns) o << "<th>" << Escape(c) << "</th>";
  o << "</tr>\n</thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    o << "<tr>";
    for (size_t i = 0; i < row.size(); ++i) {
      o << (i == 0 ? "<th class=\"row\">" : "<td>") << Escape(row[i])
        << (i == 0 ? "</th>" : "</td>");
    }
    o << "</tr>\n";
  }
  o << "</tbody>\n</table>\n";
  return o.str();
}

std::string MarkdownTable(const Table& t) {
  // Markdown has no column groups: the group label prefixes each column name.
  std::vector<std::string> names;
  size_t col = 0;
  for (const auto& [label, span] : t.groups) {
    for (int i = 0; i < span && col < t.columns.size(); ++i, ++col) {
      names.push_back(label.empty() ? t.columns[col] : label + " " + t.columns[col]);
    }
  }
  for (; col < t.columns.size(); ++col) names.push_back(t.columns[col]);
  std::ostringstream o;
  o << "|";
  for (const std::string& n : names) o << " " << n << " |";
  o << "\n|";
  for (size_t i = 0; i < names.size(); ++i) o << (i == 0 ? ":---|" : "---:|");
  o << "\n";
  // Free text (a file's method name or inputs) may hold a pipe or a line break.
  const auto cell = [](const std::string& c) {
    std::string out;
    for (char ch : c) {
      if (ch == '|') {
        out += "\\|";
      } else {
        out += ch == '\n' ? ' ' : ch;
      }
    }
    return out;
  };
  for (const auto& row : t.rows) {
    o << "|";
    for (const std::string& c : row) o << " " << cell(c) << " |";
    o << "\n";
  }
  return o.str();
}

std::string TextTable(const Table& t) {
  std::vector<size_t> width(t.columns.size(), 0);
  for (size_t i = 0; i < t.columns.size(); ++i) width[i] = t.columns[i].size();
  const auto len = [](const std::string& s) {
    size_t n = 0;  // count UTF-8 code points, not bytes
    for (unsigned char c : s) n += (c & 0xC0) != 0x80 ? 1 : 0;
    return n;
  };
  for (size_t i = 0; i < t.columns.size(); ++i) width[i] = len(t.columns[i]);
  for (const auto& row : t.rows) {
    for (size_t i = 0; i < row.size() && i < width.size(); ++i)
      width[i] = std::max(width[i], len(row[i]));
  }
  const auto pad = [&len](const std::string& s, size_t w, bool left) {
    const std::string fill(w > len(s) ? w - len(s) : 0, ' ');
    return left ? s + fill : fill + s;
  };
  std::ostringstream o;
  if (!t.groups.empty()) {
    size_t col = 0;
    for (const auto& [label, span] : t.groups) {
      size_t w = 0;
      for (int i = 0; i < span && col < width.size(); ++i, ++col) w += width[col] + 2;
      o << pad(label, w, true);
    }
    o << "\n";
  }
  for (size_t i = 0; i < t.columns.size(); ++i) o << pad(t.columns[i], width[i], i == 0) << "  ";
  o << "\n";
  for (const auto& row : t.rows) {
    for (size_t i = 0; i < row.size(); ++i) o << pad(row[i], width[i], i == 0) << "  ";
    o << "\n";
  }
  return o.str();
}

}  // namespace stowsim::eval::internal
