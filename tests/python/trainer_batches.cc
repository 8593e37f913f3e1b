// Writes the first rows of the C++ trainer's epoch, as `stowsim train` reads
// them (apps' ShardSampleSource, the split, the epoch plan, the batch loader
// and MakeBatch), so test_stowsim.py can compare stowsim.torch.VoxelDataset
// with them. Usage: trainer_batches DATA METHOD SEED EPOCH ROWS OUT
// OUT: per row the episode index (uint64), then input (6 x 32^3), target
// (3 x 32^3) and mask (3), float32, native byte order.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "apps/method_inputs.h"
#include "core/voxel_grid.h"
#include "model/batch.h"
#include "model/internal/batch_loader.h"
#include "model/method.h"
#include "model/plan/epoch_plan.h"

int main(int argc, char** argv) {
  using namespace stowsim;
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s DATA METHOD SEED EPOCH ROWS OUT\n", argv[0]);
    return 2;
  }
  const model::MethodInfo& method = model::MethodByCli(argv[2]);
  const apps::ShardSampleSource source({argv[1]}, method);
  const model::EpisodeSplit split = model::SplitEpisodes(source, 0.1);
  std::vector<model::PlannedSample> plan =
      model::PlanEpoch(source, split.train, std::strtoull(argv[3], nullptr, 10), std::atoi(argv[4]),
                       method.all_mask_patterns);
  const size_t rows = std::min(plan.size(), static_cast<size_t>(std::atoi(argv[5])));
  plan.resize(rows);
  std::vector<uint64_t> episodes;
  for (const model::PlannedSample& p : plan) episodes.push_back(source.episode(p.index));
  model::internal::BatchLoader loader(source, plan, rows);
  model::Batch b;
  if (!loader.Next(&b)) return 1;
  std::ofstream out(argv[6], std::ios::binary);
  for (size_t i = 0; i < rows; ++i) {
    const auto row = static_cast<int64_t>(i);
    out.write(reinterpret_cast<const char*>(&episodes[i]), sizeof(uint64_t));
    for (const torch::Tensor& t : {b.input[row], b.target[row], b.mask[row]}) {
      const torch::Tensor c = t.contiguous();
      out.write(reinterpret_cast<const char*>(c.data_ptr<float>()),
                static_cast<std::streamsize>(c.numel() * sizeof(float)));
    }
  }
  return out ? 0 : 1;
}
