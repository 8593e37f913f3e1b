#include "eval/internal/matching.h"

#include <algorithm>
#include <sstream>
#include <utility>

#include "core/errors.h"
#include "eval/internal/rows.h"

namespace stowsim::eval::internal {

using io::EpisodePrediction;
using io::PredictionFile;

TestDataset OpenTestDataset(const std::string& dir) {
  TestDataset d;
  d.dir = dir;
  d.index = io::OpenDatasets({dir});
  for (const io::DatasetIndex::Shard& shard : d.index.shards) {
    for (const io::EpisodeSummary& s : shard.episodes) d.episodes[s.index] = s;
    d.family = shard.info.family;
  }
  return d;
}

std::string EpisodeField(uint64_t episode, const std::string& field) {
  return "episode " + std::to_string(episode) + (field.empty() ? "" : "." + field);
}

int MatchDataset(const PredictionFile& file, const std::string& source,
                 const std::vector<TestDataset>& datasets) {
  if (datasets.size() == 1) return 0;
  const EpisodePrediction* first = nullptr;
  for (const EpisodePrediction& e : file.episodes) {
    if (!e.content_hash.empty()) {
      first = &e;
      break;
    }
  }
  if (first == nullptr) {
    ThrowInputError(source, "content_hash", "(empty in every episode)",
                    "with several --data datasets every prediction needs the episode's content "
                    "hash to tell which dataset it is for");
  }
  std::vector<int> matches;
  for (size_t d = 0; d < datasets.size(); ++d) {
    const auto it = datasets[d].episodes.find(first->episode);
    if (it != datasets[d].episodes.end() && it->second.content_hash == first->content_hash) {
      matches.push_back(static_cast<int>(d));
    }
  }
  if (matches.empty()) {
    ThrowInputError(source, EpisodeField(first->episode, "content_hash"), first->content_hash,
                    "matches no episode of the --data datasets (predictions made for another "
                    "dataset?)");
  }
  if (matches.size() > 1) {
    ThrowInputError(source, EpisodeField(first->episode, "content_hash"), first->content_hash,
                    "matches episodes of several --data datasets (" + datasets[matches[0]].dir +
                        ", " + datasets[matches[1]].dir + "); give each dataset once");
  }
  return matches.front();
}

void CheckFile(const PredictionFile& file, const std::string& source, const TestDataset& d, int k) {
  if (file.k != k) {
    ThrowInputError(source, "k", std::to_string(file.k),
                    "must be " + std::to_string(k) + ", the K this evaluation asks for (--k)");
  }
  for (const EpisodePrediction& e : file.episodes) {
    const auto it = d.episodes.find(e.episode);
    if (it == d.episodes.end()) {
      ThrowInputError(source, EpisodeField(e.episode), "(unknown)",
                      "dataset " + d.dir + " has no such episode (it has " +
                          std::to_string(d.episodes.size()) + " episodes)");
    }
    if (!e.content_hash.empty() && e.content_hash != it->second.content_hash) {
      ThrowInputError(source, EpisodeField(e.episode, "content_hash"), e.content_hash,
                      "must equal the dataset's " + it->second.content_hash + " (" + d.dir +
                          "; predictions made for another dataset or an older version?)");
    }
    if (static_cast<int>(e.top_k.size()) > file.k) {
      ThrowInputError(source, EpisodeField(e.episode, "top_k"), std::to_string(e.top_k.size()),
                      "must hold at most k = " + std::to_string(file.k) + " placements");
    }
  }
}

MatchedFiles MatchFiles(const std::vector<PredictionFile>& predictions,
                        const std::vector<std::string>& sources,
                        const std::vector<TestDataset>& datasets, int k) {
  MatchedFiles out;
  out.lookup.resize(predictions.size());
  for (size_t f = 0; f < predictions.size(); ++f) {
    const PredictionFile& file = predictions[f];
    const int d = MatchDataset(file, sources[f], datasets);
    CheckFile(file, sources[f], datasets[d], k);
    for (const EpisodePrediction& e : file.episodes) out.lookup[f][e.episode] = &e;
    auto it = std::find_if(out.methods.begin(), out.methods.end(),
                           [&file](const MethodFiles& m) { return m.name == file.method; });
    if (it == out.methods.end()) {
      MethodFiles m;
      m.name = file.method;
      m.k = file.k;
      m.candidates = file.candidates;
      m.file_of_dataset.assign(datasets.size(), -1);
      out.methods.push_back(m);
      it = out.methods.end() - 1;
    }
    if (TryParse<RowKind>(file.method)) {  // a built-in row's name
      ThrowInputError(sources[f], "method", file.method,
                      "is the name of a built-in row; rename it");
    }
    if (it->file_of_dataset[d] >= 0) {
      ThrowInputError(sources[f], "method", file.method,
                      "a second file of this method for " + datasets[d].dir +
                          " (first: " + sources[it->file_of_dataset[d]] +
                          "); give each model its own row with --pred LABEL=FILE or "
                          "`stowsim predict --name LABEL`");
    }
    it->file_of_dataset[d] = static_cast<int>(f);
    it->candidates = std::max(it->candidates, file.candidates);
  }
  return out;
}

std::vector<std::string> CheckMissing(const MatchedFiles& matched,
                                      const std::vector<std::string>& sources,
                                      const std::vector<TestDataset>& datasets,
                                      bool allow_missing) {
  std::vector<std::string> notes;
  for (const MethodFiles& m : matched.methods) {
    for (size_t d = 0; d < datasets.size(); ++d) {
      std::vector<uint64_t> missing;
      const int f = m.file_of_dataset[d];
      for (const auto& [index, summary] : datasets[d].episodes) {
        if (f < 0 || matched.lookup[f].count(index) == 0) missing.push_back(index);
      }
      if (missing.empty()) continue;
      std::ostringstream list;
      for (size_t i = 0; i < missing.size() && i < 20; ++i) list << (i ? ", " : "") << missing[i];
      if (missing.size() > 20) list << ", ...";
      if (!allow_missing) {
        const std::string what = f >= 0 ? "episodes" : "dataset " + datasets[d].dir;
        ThrowInputError(f >= 0 ? sources[f] : "method " + m.name, what,
                        std::to_string(missing.size()) + " of " +
                            std::to_string(datasets[d].episodes.size()) + " episodes missing (" +
                            list.str() + ")",
                        "every episode of " + datasets[d].dir +
                            " needs a prediction; --allow-missing scores missing ones as failures");
      }
      notes.push_back(m.name + ": " + std::to_string(missing.size()) + " of " +
                      std::to_string(datasets[d].episodes.size()) + " episodes of " +
                      datasets[d].dir + " have no prediction and are scored as failures (" +
                      list.str() + ")");
    }
  }
  return notes;
}

}  // namespace stowsim::eval::internal
