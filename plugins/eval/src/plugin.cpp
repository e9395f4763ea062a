#include "eval.hpp"

CMPFLOW_PLUGIN("eval", "0.1.0", r) {
  cmpflow::eval::register_tables(r);
  cmpflow::eval::register_figures(r);
  cmpflow::eval::register_curves(r);
  cmpflow::eval::register_report(r);
  cmpflow::eval::register_paired(r);
}
