#pragma once
/// @file Test support: rewrite a root attribute of an HDF5 file in place with
/// the HDF5 C API, as a user with h5py could: `data_version` of a shard
/// (docs/dataset.md), to make a dataset of another data version (or one from
/// before the attribute existed) out of a freshly generated one, or a count
/// that claims more than the file holds.

#include <hdf5.h>

#include <filesystem>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "io/dataset.h"

namespace stowsim::testing {

/// Sets the root attribute `name` of the HDF5 file at `path` to `value`
/// (int32, as the writers store their counts and versions); deletes the
/// attribute when `value` is empty.
inline void SetRootIntAttribute(const std::string& path, const char* name,
                                std::optional<int> value) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0) << path;
  if (H5Aexists(file, name) > 0) {
    EXPECT_GE(H5Adelete(file, name), 0);
  }
  if (value) {
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attribute = H5Acreate2(file, name, H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(attribute, 0);
    EXPECT_GE(H5Awrite(attribute, H5T_NATIVE_INT, &*value), 0);
    H5Aclose(attribute);
    H5Sclose(space);
  }
  H5Fclose(file);
}

/// Sets `data_version` of the shard at `path` to `value`; deletes the
/// attribute when `value` is empty.
inline void SetDataVersion(const std::string& path, std::optional<int> value) {
  SetRootIntAttribute(path, "data_version", value);
}

/// Copies the dataset directory `from` to `to` (replacing it) and sets the
/// data_version of every complete shard of the copy to `value`.
inline void CopyDatasetAsVersion(const std::string& from, const std::string& to,
                                 std::optional<int> value) {
  std::filesystem::remove_all(to);
  std::filesystem::copy(from, to, std::filesystem::copy_options::recursive);
  for (const std::string& shard : io::ListShards(to)) SetDataVersion(shard, value);
}

}  // namespace stowsim::testing
