#pragma once
/// @file Field tables: one row per stored field of an HDF5 group — its name,
/// file type, shape and the member it lives in — from which the group is
/// written, read (with shape checks) and hashed.
///
/// A table is a `FieldTable<S>` over a struct S. Rows are in file order: the
/// writer creates the datasets in that order and the reader reads and checks
/// them in it, so its first complaint is about the first bad dataset. The
/// content hash visits the same rows (in table order unless the caller names
/// another order) and writes each in the encoding of content_hash.h.
///
/// Shapes name their extents: a `Dim` is a fixed size (3), a name ("N") bound
/// by the first dataset read with it and required of every later one, or
/// Dim::Any(). On writing, the one extent that is not fixed is the element
/// count divided by the fixed ones.

#include <algorithm>
#include <cstring>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "io/internal/content_hash.h"
#include "io/internal/hdf5_file.h"

namespace stowsim::io::internal {

/// One extent of a dataset shape.
struct Dim {
  Dim(int64_t fixed_size) : size(fixed_size) {}        // NOLINT(runtime/explicit)
  Dim(const char* extent_name) : name(extent_name) {}  // NOLINT(runtime/explicit)
  static Dim Any() { return Dim(int64_t{-1}); }

  int64_t size = -1;           ///< >= 0: fixed
  const char* name = nullptr;  ///< set: a named extent
};
using Shape = std::vector<Dim>;

/// What the reader of one episode group carries from field to field.
struct ReadContext {
  std::string file;                        ///< for messages
  std::map<std::string, int64_t> extents;  ///< named extents bound so far
  /// Paths (relative to the episode group, "perception/voxels") to read; empty:
  /// everything. A path selects the groups above it and everything below it.
  std::vector<std::string> only;
  std::string prefix;  ///< the group being read, relative to the episode ("" or "items/")

  bool Wanted(const std::string& name) const;
};

/// Throws InputError "<file>: <node>/<name> = shape [a, b], <rule>" unless `dims`
/// matches `shape`; then binds the shape's unbound named extents.
void CheckShape(ReadContext* context, const Node& node, const std::string& name,
                const std::vector<hsize_t>& dims, const Shape& shape, const std::string& rule);

/// The dims for writing `count` elements in `shape` (see the file comment).
std::vector<hsize_t> WriteDims(const Shape& shape, size_t count);

template <typename S>
struct Field {
  std::string name;  ///< dataset or group name inside the parent
  std::function<void(const S&, const Node&)> write;
  std::function<void(S*, const Node&, ReadContext*)> read;
  std::function<void(const S&, Hasher*)> hash;  ///< empty: contributes nothing (a check)
};
template <typename S>
using FieldTable = std::vector<Field<S>>;

template <typename S>
void WriteFields(const FieldTable<S>& table, const S& s, const Node& node) {
  for (const Field<S>& f : table)
    if (f.write) f.write(s, node);
}

template <typename S>
void ReadFields(const FieldTable<S>& table, S* s, const Node& node, ReadContext* context) {
  for (const Field<S>& f : table)
    if (f.read && context->Wanted(f.name)) f.read(s, node, context);
}

template <typename S>
void HashFields(const FieldTable<S>& table, const S& s, Hasher* h) {
  for (const Field<S>& f : table)
    if (f.hash) f.hash(s, h);
}

/// Hashes the rows in the order of `order` (field names), which must name every
/// hashed row exactly once; throws std::logic_error otherwise (a table bug).
template <typename S>
void HashFieldsInOrder(const FieldTable<S>& table, const std::vector<std::string>& order,
                       const S& s, Hasher* h) {
  size_t hashed = 0;
  for (const Field<S>& f : table) hashed += f.hash ? 1 : 0;
  if (hashed != order.size()) throw std::logic_error("hash order does not list every field");
  for (size_t k = 0; k < order.size(); ++k) {
    const auto it = std::find_if(table.begin(), table.end(),
                                 [&](const Field<S>& f) { return f.name == order[k] && f.hash; });
    if (it == table.end() ||
        std::find(order.begin(), order.begin() + k, order[k]) != order.begin() + k) {
      throw std::logic_error("hash order names an unknown or repeated field " + order[k]);
    }
    it->hash(s, h);
  }
}

namespace field_detail {

template <typename C>
void Assign(C* out, std::vector<typename C::value_type>&& values) {
  if constexpr (std::is_same_v<C, std::vector<typename C::value_type>>) {
    *out = std::move(values);
  } else {  // std::array: the shape check fixed the element count
    if (values.size() != out->size()) throw std::logic_error("array field has a non-fixed shape");
    std::copy(values.begin(), values.end(), out->begin());
  }
}

/// The byte offset of `member` in Row (a standard-layout struct).
template <typename Row, typename M>
size_t OffsetOf(M Row::*member) {
  static const Row row{};
  return static_cast<size_t>(reinterpret_cast<const char*>(&(row.*member)) -
                             reinterpret_cast<const char*>(&row));
}

}  // namespace field_detail

/// A scalar dataset of file type FileT holding s.*member (converted with static_cast).
template <typename FileT, typename S, typename M>
Field<S> ScalarField(const char* name, M S::*member) {
  return {
      name,
      [=](const S& s, const Node& n) { n.WriteScalar<FileT>(name, static_cast<FileT>(s.*member)); },
      [=](S* s, const Node& n, ReadContext*) {
        s->*member = static_cast<M>(n.ReadScalar<FileT>(name));
      },
      [=](const S& s, Hasher* h) { h->Value<FileT>(static_cast<FileT>(s.*member)); }};
}

/// A scalar variable-length string dataset.
template <typename S>
Field<S> StringField(const char* name, std::string S::*member) {
  return {name, [=](const S& s, const Node& n) { n.WriteString(name, s.*member); },
          [=](S* s, const Node& n, ReadContext*) { s->*member = n.ReadString(name); },
          [=](const S& s, Hasher* h) { h->String(s.*member); }};
}

/// A 1-D string dataset whose length is the one extent of `shape`.
template <typename S>
Field<S> StringsField(const char* name, std::vector<std::string> S::*member, Shape shape,
                      const char* rule) {
  return {name, [=](const S& s, const Node& n) { n.WriteStrings(name, s.*member); },
          [=](S* s, const Node& n, ReadContext* context) {
            s->*member = n.ReadStrings(name);
            CheckShape(context, n, name, {(s->*member).size()}, shape, rule);
          },
          [=](const S& s, Hasher* h) { h->Strings(s.*member); }};
}

/// A numeric dataset of element type T (in memory and, little-endian, on disk)
/// holding the std::vector<T> or std::array<T, n> s.*member, row-major.
template <typename T, typename S, typename C>
Field<S> ArrayField(const char* name, C S::*member, Shape shape, const char* rule,
                    Storage storage = {}) {
  static_assert(std::is_same_v<typename C::value_type, T>);
  return {name,
          [=](const S& s, const Node& n) {
            const C& c = s.*member;
            n.WriteArray<T>(name, WriteDims(shape, c.size()), c.data(), storage);
          },
          [=](S* s, const Node& n, ReadContext* context) {
            std::vector<hsize_t> dims;
            std::vector<T> values = n.ReadArray<T>(name, &dims);
            CheckShape(context, n, name, dims, shape, rule);
            field_detail::Assign(&(s->*member), std::move(values));
          },
          [=](const S& s, Hasher* h) { h->Array((s.*member).data(), (s.*member).size()); }};
}

/// An image (H x W, or H x W x channels) of OpenCV type `cv_type` (CV_8UC1,
/// CV_8UC3 or CV_32FC1). In memory BGR; `rgb_on_disk` swaps to RGB for the file
/// only (the hash sees the memory order). An empty image is stored as 0 x 0.
template <typename S>
Field<S> ImageField(const char* name, cv::Mat S::*member, int cv_type, Shape shape,
                    const char* rule, Storage storage, bool rgb_on_disk = false) {
  const int channels = CV_MAT_CN(cv_type);
  const Scalar type = CV_MAT_DEPTH(cv_type) == CV_32F ? Scalar::kFloat32 : Scalar::kUint8;
  return {name,
          [=](const S& s, const Node& n) {
            const cv::Mat& image = s.*member;
            cv::Mat disk;
            if (!rgb_on_disk) {
              disk = image.isContinuous() ? image : image.clone();
            } else if (!image.empty()) {
              cv::cvtColor(image, disk, cv::COLOR_BGR2RGB);
            }
            std::vector<hsize_t> dims{static_cast<hsize_t>(image.rows),
                                      static_cast<hsize_t>(image.cols)};
            if (channels > 1) dims.push_back(channels);
            n.WriteArray(name, dims, type, disk.ptr(), storage);
          },
          [=](S* s, const Node& n, ReadContext* context) {
            std::vector<unsigned char> bytes;
            const std::vector<hsize_t> dims = n.ReadArray(name, type, &bytes);
            CheckShape(context, n, name, dims, shape, rule);
            cv::Mat& image = s->*member;
            image = cv::Mat();
            if (dims[0] == 0 || dims[1] == 0) return;
            const cv::Mat view(static_cast<int>(dims[0]), static_cast<int>(dims[1]), cv_type,
                               bytes.data());
            if (rgb_on_disk) {
              cv::cvtColor(view, image, cv::COLOR_RGB2BGR);
            } else {
              image = view.clone();
            }
          },
          [=](const S& s, Hasher* h) { h->Image(s.*member, channels); }};
}

/// A group holding the rows of `children`, over the same struct.
template <typename S>
Field<S> GroupField(const char* name, FieldTable<S> children) {
  return {name, [=](const S& s, const Node& n) { WriteFields(children, s, n.CreateGroup(name)); },
          [=](S* s, const Node& n, ReadContext* context) {
            const std::string outer = context->prefix;
            context->prefix += std::string(name) + "/";
            ReadFields(children, s, n.OpenGroup(name), context);
            context->prefix = outer;
          },
          [=](const S& s, Hasher* h) { HashFields(children, s, h); }};
}

/// A group that exists when s.*member holds a value; hashed only when present,
/// after the group's name as a string, so content without it keeps its hash.
template <typename S, typename T>
Field<S> OptionalGroupField(const char* name, std::optional<T> S::*member, FieldTable<T> children) {
  return {name,
          [=](const S& s, const Node& n) {
            if (s.*member) WriteFields(children, *(s.*member), n.CreateGroup(name));
          },
          [=](S* s, const Node& n, ReadContext* context) {
            if (!n.Has(name)) return;
            const std::string outer = context->prefix;
            context->prefix += std::string(name) + "/";
            T t{};
            ReadFields(children, &t, n.OpenGroup(name), context);
            context->prefix = outer;
            s->*member = std::move(t);
          },
          [=](const S& s, Hasher* h) {
            if (!(s.*member)) return;
            h->String(name);
            HashFields(children, *(s.*member), h);
          }};
}

/// One column of a table of rows: a compound member, or a 1-D dataset of a group.
template <typename Row>
struct Column {
  CompoundMember member;  ///< name, offset in Row, file type
  std::function<void(const std::vector<Row>&, const Node&)> write;  ///< as a dataset
  std::function<void(std::vector<Row>*, const Node&, ReadContext*, const Shape&, const char*)>
      read;                                       ///< as a dataset
  std::function<void(const Row&, Hasher*)> hash;  ///< one value
};

/// Row member `member` stored as FileT and hashed as HashT (both default to its type).
template <typename FileT, typename HashT = FileT, typename Row, typename M>
Column<Row> ColumnOf(const char* name, M Row::*member) {
  Column<Row> c;
  c.member = {name, field_detail::OffsetOf(member), ScalarOf<FileT>::value};
  c.write = [=](const std::vector<Row>& rows, const Node& n) {
    std::vector<FileT> values;
    values.reserve(rows.size());
    for (const Row& r : rows) values.push_back(static_cast<FileT>(r.*member));
    n.WriteArray<FileT>(name, {rows.size()}, values.data());
  };
  c.read = [=](std::vector<Row>* rows, const Node& n, ReadContext* context, const Shape& shape,
               const char* rule) {
    std::vector<hsize_t> dims;
    const std::vector<FileT> values = n.ReadArray<FileT>(name, &dims);
    CheckShape(context, n, name, dims, shape, rule);
    rows->resize(values.size());
    for (size_t i = 0; i < values.size(); ++i) (*rows)[i].*member = static_cast<M>(values[i]);
  };
  c.hash = [=](const Row& r, Hasher* h) {
    h->Value<HashT>(static_cast<HashT>(static_cast<FileT>(r.*member)));
  };
  return c;
}

/// The hash of a table of rows: the row count (uint64), then row by row each
/// column's value.
template <typename Row>
void HashRows(const std::vector<Column<Row>>& columns, const std::vector<Row>& rows, Hasher* h) {
  h->Value<uint64_t>(rows.size());
  for (const Row& r : rows)
    for (const Column<Row>& c : columns) c.hash(r, h);
}

/// The compound type of the columns (memory layout: Row; members are stored
/// with their memory type, so every FileT must be the member's own type).
template <typename Row>
CompoundType CompoundTypeOf(const std::vector<Column<Row>>& columns) {
  std::vector<CompoundMember> members;
  for (const Column<Row>& c : columns) members.push_back(c.member);
  return CompoundType(sizeof(Row), members);
}

/// A 1-D compound dataset of the rows s.*member; check(row, file, object) is
/// called for each row read with its object path ("…/affordances[3]").
template <typename S, typename Row, typename F>
Field<S> CompoundField(const char* name, std::vector<Row> S::*member,
                       std::vector<Column<Row>> columns, Storage storage, F check) {
  return {name,
          [=](const S& s, const Node& n) {
            const std::vector<Row>& rows = s.*member;
            n.WriteCompound(name, CompoundTypeOf(columns), rows.size(), rows.data(), storage);
          },
          [=](S* s, const Node& n, ReadContext* context) {
            const CompoundType type = CompoundTypeOf(columns);
            size_t count = 0;
            const std::vector<unsigned char> bytes =
                n.ReadCompound(name, type.memory(), sizeof(Row), &count);
            std::vector<Row>& rows = s->*member;
            rows.resize(count);
            if (count > 0) std::memcpy(rows.data(), bytes.data(), count * sizeof(Row));
            for (size_t i = 0; i < count; ++i)
              check(rows[i], context->file, n.Child(name) + "[" + std::to_string(i) + "]");
          },
          [=](const S& s, Hasher* h) { HashRows(columns, s.*member, h); }};
}

/// A group of 1-D column datasets, one per column, each of `shape`.
template <typename S, typename Row>
Field<S> ColumnGroupField(const char* name, std::vector<Row> S::*member,
                          std::vector<Column<Row>> columns, Shape shape, const char* rule) {
  return {name,
          [=](const S& s, const Node& n) {
            const Node g = n.CreateGroup(name);
            for (const Column<Row>& c : columns) c.write(s.*member, g);
          },
          [=](S* s, const Node& n, ReadContext* context) {
            const Node g = n.OpenGroup(name);
            for (const Column<Row>& c : columns) c.read(&(s->*member), g, context, shape, rule);
          },
          [=](const S& s, Hasher* h) { HashRows(columns, s.*member, h); }};
}

/// Adds a string attribute `attribute` = value(s) to the field's dataset after writing it.
template <typename S, typename F>
Field<S> WithAttribute(Field<S> f, const char* attribute, F value) {
  const auto write = f.write;
  const std::string name = f.name;
  f.write = [=](const S& s, const Node& n) {
    write(s, n);
    n.OpenObject(name).SetAttribute(attribute, value(s));
  };
  return f;
}

/// Calls check(s, file, object path) after reading the field.
template <typename S, typename F>
Field<S> WithCheck(Field<S> f, F check) {
  const auto read = f.read;
  const std::string name = f.name;
  f.read = [=](S* s, const Node& n, ReadContext* context) {
    read(s, n, context);
    check(*s, context->file, n.Child(name));
  };
  return f;
}

/// A row that reads and writes nothing: check(s, node, context) runs when the
/// reader reaches it (a rule across the fields above it). `name` is what a
/// ReadContext::only selection must reach for the check to run.
template <typename S, typename F>
Field<S> CheckField(const char* name, F check) {
  return {name, nullptr, [=](S* s, const Node& n, ReadContext* context) { check(*s, n, context); },
          nullptr};
}

}  // namespace stowsim::io::internal
