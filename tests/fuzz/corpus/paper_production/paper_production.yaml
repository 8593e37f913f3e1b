# The paper's real production statistics (paper/vulcanvoxel-paper.tex), which
# `stowsim calibrate` holds synthetic datasets against (DESIGN.md §6a,
# docs/generating.md "The calibration report"; read by eval/paper_production.h).
# Every figure was measured against meshes reconstructed from one RGB-D view.
# Units: C_avg in cm (DESIGN.md §6), Viol in percent of cycles. Every field is
# required unless marked optional; unknown keys are refused.
#
# rows: one entry per group of cycles.
#   A published row copies a Production row of a paper table:
#     name         the key families refer to
#     description  optional, in words
#     source       "tab:<table label>, row <row name>"
#     cycles       {direct, corner, wall}: cycle counts per strategy (the
#                  table's column headers); the strategy mix is computed from them
#     c_avg_cm     {direct, corner, wall[, all]}: mean C of the executed
#                  critical pose; without `all`, All is the cycle-weighted mean
#     viol_pct     optional {direct, corner, wall, all}, each optional: Viol
#   A derived row is computed by the code, never typed in:
#     derive: {from: A, minus: B}   the cycles of published row A that are not
#                                   in published row B (B a subset of A), per
#                                   strategy s:
#       n(s) = n_A(s) - n_B(s)
#       C(s) = (n_A(s) * C_A(s) - n_B(s) * C_B(s)) / n(s)
#       Viol(s) = (n_A(s) * Viol_A(s) - n_B(s) * Viol_B(s)) / n(s), and 0 when
#                 Viol_A(s) = 0 (a subset of cycles without violation has none)
#     and All is the cycle-weighted mean of the strategies. A derived row gives
#     no source, cycles, c_avg_cm or viol_pct of its own.
rows:
  - name: july_all
    description: all 1,000 July 2025 production cycles
    source: "tab:main_results, row Production"
    cycles: {direct: 508, corner: 288, wall: 204}
    c_avg_cm: {direct: 0.63, corner: 1.39, wall: 0.77, all: 0.88}  # Wall omits reach cost
    viol_pct: {direct: 0, corner: 0, wall: 0, all: 0}
  - name: july_high_clutter
    description: the 222 July cycles with GCU > 0.5
    source: "tab:gcu_results, row Production"
    cycles: {direct: 78, corner: 57, wall: 87}
    c_avg_cm: {direct: 1.01, corner: 2.29, wall: 0.22}
    # tab:gcu_results has no Viol column (the 222 are among the 1,000 above,
    # none of which had a violation).
  - name: july_low_clutter
    description: the 778 July cycles with GCU <= 0.5 (all 1,000 minus the 222 of high clutter)
    # Gives 430 / 231 / 117 cycles, C = 0.56 / 1.17 / 1.18 cm, mix 55.3 / 29.7 / 15.0 %, Viol 0.
    derive: {from: july_all, minus: july_high_clutter}

# families: which scene family (the shards' `family` attribute) is held against
# which row, with the limits that differ between families:
#   viol_max_pct  Production Viol against the reconstruction (All) must be <= this
#   gcu_above     optional: every episode's GCU must be above this
families:
  - {family: default, row: july_low_clutter, viol_max_pct: 2}
  - {family: high_clutter, row: july_high_clutter, viol_max_pct: 5, gcu_above: 0.5}

# rules: the verdicts every listed family gets, each judged on the point
# estimate (the 95 % bootstrap interval is shown beside it).
rules:
  # Production C_avg against the reconstruction, per strategy, within
  # ±max(c_avg_relative * paper, c_avg_absolute_cm) of the paper's.
  c_avg_relative: 0.25
  c_avg_absolute_cm: 0.15
  mix_points: 5             # the strategy mix within ± this many percentage points, per strategy
  oracle_cov5_min: 0.9      # the Oracle's Cov_5 against the reconstruction, in every strategy
  replay_success_min: 0.9   # share of episodes whose stored production replay succeeded
