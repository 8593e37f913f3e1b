# io/: reading and writing stowsim's files (DESIGN.md §2, "File formats").
#
# Three libraries, one folder, split by what they need so that each sits where
# its users are:
#   io/mesh/    stowsim::io_mesh     item meshes and PLY export (assimp); below
#                                    sim/, which reads item meshes with it.
#   io/framing/ stowsim::io_framing  the checksum trailer that frames a
#                                    checkpoint file (xxHash); below model/,
#                                    which must build without sim.
#   io/         stowsim::io          the formats of the types it stores, above
#                                    validator/: dataset shards and the one
#                                    dataset index (OpenDatasets), episodes,
#                                    prediction files, scene directories, RGB-D
#                                    view folders, the distill teacher cache
#                                    and the COCO export.
stowsim_module(io_mesh
  SOURCES mesh/mesh_io.cc
  DEPS stowsim::core assimp::assimp)
stowsim_module(io_framing
  SOURCES framing/checksum_trailer.cc
  DEPS stowsim::core PkgConfig::XXHASH)
stowsim_module(io
  SOURCES coco.cc dataset.cc image_file.cc internal/camera_matrix.cc internal/content_hash.cc
          internal/field_table.cc internal/hdf5_file.cc internal/shard_schema.cc
          internal/stored_episode.cc predictions.cc rgbd_view.cc scene_io.cc teacher_cache.cc
  DEPS stowsim::core stowsim::sim stowsim::validator stowsim::io_mesh stowsim::hdf5
       PkgConfig::XXHASH stowsim::opencv nlohmann_json::nlohmann_json)
