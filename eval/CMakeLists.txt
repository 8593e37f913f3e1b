stowsim_module(eval
  SOURCES calibration.cc calibration_report.cc evaluate.cc evaluation.cc internal/bootstrap.cc
          internal/distillation.cc internal/gallery.cc internal/matching.cc
          internal/report_charts.cc internal/report_format.cc internal/report_tables.cc
          internal/rows.cc internal/scoring.cc internal/splits.cc paper_production.cc report.cc
  DEPS stowsim::core stowsim::validator stowsim::io stowsim::generator)
