#pragma once
/// @file Matching prediction files to the test datasets and refusing the files
/// that do not fit them (the checks `stowsim evaluate` makes before scoring).
/// Every refusal throws InputError naming the file, the field, the value and
/// the rule.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "io/dataset.h"
#include "io/predictions.h"

namespace stowsim::eval::internal {

/// A --data dataset as the evaluation matches files to it: the dataset index
/// of its one directory and its episodes by dataset index.
struct TestDataset {
  std::string dir;                                  ///< as given
  std::string family;                               ///< the scene family of its last shard
  io::DatasetIndex index;                           ///< io::OpenDatasets({dir})
  std::map<uint64_t, io::EpisodeSummary> episodes;  ///< by dataset index
};

/// Indexes the dataset `dir` (io::OpenDatasets). Throws InputError as it does.
TestDataset OpenTestDataset(const std::string& dir);

/// "episode 7" or "episode 7.field": the field part of a message.
std::string EpisodeField(uint64_t episode, const std::string& field = "");

/// A method's prediction files: at most one per dataset.
struct MethodFiles {
  std::string name;
  int k = 0, candidates = 0;
  std::vector<int> file_of_dataset;  ///< index into the files per dataset; -1: none
};

/// The prediction files matched to the datasets and grouped into methods.
struct MatchedFiles {
  std::vector<MethodFiles> methods;  ///< in order of first appearance
  /// Per file, its predictions by episode index (pointers into the files).
  std::vector<std::map<uint64_t, const io::EpisodePrediction*>> lookup;
};

/// Matches every file to its dataset (MatchDataset), checks it (CheckFile) and
/// groups the files by method name. Throws InputError for a file that matches
/// no dataset or several, does not fit its dataset, takes a built-in row's
/// name, or is a second file of its method for one dataset. `predictions` must
/// outlive the result.
MatchedFiles MatchFiles(const std::vector<io::PredictionFile>& predictions,
                        const std::vector<std::string>& sources,
                        const std::vector<TestDataset>& datasets, int k);

/// The dataset a prediction file belongs to, by its content hashes (with one
/// dataset: that one).
int MatchDataset(const io::PredictionFile& file, const std::string& source,
                 const std::vector<TestDataset>& datasets);

/// Refuses a file that does not fit its dataset (everything but missing
/// episodes): a k other than `k`, an unknown episode, a content hash that
/// disagrees, more than k top placements.
void CheckFile(const io::PredictionFile& file, const std::string& source, const TestDataset& d,
               int k);

/// The episodes of each dataset a method's files do not cover: refused with
/// InputError, or (allow_missing) one note per method and dataset, in the
/// order of `matched.methods` then datasets.
std::vector<std::string> CheckMissing(const MatchedFiles& matched,
                                      const std::vector<std::string>& sources,
                                      const std::vector<TestDataset>& datasets, bool allow_missing);

}  // namespace stowsim::eval::internal
