// cll_paired A.csv[,A2.csv...] B.csv[,B2.csv...] [DIMS]: the difference of two models'
// conditional log-likelihoods on the same demonstrations, from the cll_per_demo.csv files
// learning.EvaluateCLL writes (header "index,task,cll"; one row per demonstration of the split).
//
// One file per side: the paired difference. Both models were scored on the same demonstrations,
// so the difference per demonstration removes what the demonstrations share (some are hard for
// every model) and its standard error is far smaller than the two unpaired ones. It covers the
// test split's sampling only, not the training's: two trainings of one model that differ only in
// the seed differ by more than that (docs/results.md, Table 1).
//
// Several files per side, comma-separated: trainings of each model with different seeds, all
// scored on the same split. The difference is that of the models' means over their trainings;
// its standard error adds the spread between trainings (Welch: s_A^2/k_A + s_B^2/k_B over the
// trainings' mean CLLs, each side needing two or more) to the paired one of the averaged
// per-demonstration difference — the test of "model A at least matches model B" that Table 1's
// columns need.
//
// Prints mean(A - B) with its standard error, per demonstration and, with DIMS (the weights'
// dimension), per weight dimension, and how many standard errors it is from zero.
// Exit codes: 0 done, 1 bad input (a file that cannot be read, a malformed row, rows that do not
// pair up, one side with several trainings and the other with one), 2 bad usage.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cmpflow/error.hpp"

namespace {

struct Row {
  long index = 0;
  long task = 0;
  double cll = 0.0;
};

// `text` converted whole by `convert` (std::stol or std::stod), else an Error saying where and
// that it is not `what`.
template <class T, class Convert>
T parse(const std::string& text, const std::string& where, const char* what, Convert convert) {
  std::size_t used = 0;
  T v{};
  try {
    v = convert(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(static_cast<double>(v))) {
    throw cmpflow::Error(where + ": '" + text + "' is not " + what);
  }
  return v;
}

long to_long(const std::string& text, const std::string& where) {
  return parse<long>(text, where, "an integer",
                     [](const std::string& t, std::size_t* used) { return std::stol(t, used); });
}

double to_double(const std::string& text, const std::string& where) {
  return parse<double>(text, where, "a finite number",
                       [](const std::string& t, std::size_t* used) { return std::stod(t, used); });
}

std::vector<Row> read_rows(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw cmpflow::Error(path + ": cannot be read");
  std::string line;
  if (!std::getline(in, line) || line != "index,task,cll") {
    throw cmpflow::Error(path +
                         ":1: expected the header 'index,task,cll' of a cll_per_demo.csv "
                         "(learning.EvaluateCLL's artifact), found '" +
                         line + "'");
  }
  std::vector<Row> rows;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(number);
    std::stringstream fields(line);
    std::string a, b, c, extra;
    if (!std::getline(fields, a, ',') || !std::getline(fields, b, ',') ||
        !std::getline(fields, c, ',') || std::getline(fields, extra, ',')) {
      throw cmpflow::Error(where + ": expected three fields 'index,task,cll', found '" + line +
                           "'");
    }
    rows.push_back({to_long(a, where), to_long(b, where), to_double(c, where)});
  }
  if (rows.size() < 2) {
    throw cmpflow::Error(path + ": " + std::to_string(rows.size()) +
                         " demonstration(s); a standard error needs at least two");
  }
  return rows;
}

// The files of one side: `list` split at commas.
std::vector<std::string> split_list(const std::string& list) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string item = list.substr(start, comma == std::string::npos ? comma : comma - start);
    if (item.empty()) throw cmpflow::Error("'" + list + "': an empty file name in the list");
    out.push_back(item);
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

// Every file's rows must be the same demonstrations in the same order as the first's.
void check_pairs(const std::vector<Row>& first, const std::string& first_path,
                 const std::vector<Row>& other, const std::string& other_path) {
  if (first.size() != other.size()) {
    throw cmpflow::Error(first_path + " has " + std::to_string(first.size()) + " rows, " +
                         other_path + " " + std::to_string(other.size()) +
                         ": not scored on the same demonstrations");
  }
  for (std::size_t i = 0; i < first.size(); ++i) {
    if (first[i].index != other[i].index || first[i].task != other[i].task) {
      throw cmpflow::Error(
          "row " + std::to_string(i + 1) + ": demonstration " + std::to_string(first[i].index) +
          " (task " + std::to_string(first[i].task) + ") in " + first_path + " but " +
          std::to_string(other[i].index) + " (task " + std::to_string(other[i].task) + ") in " +
          other_path + ": not scored on the same demonstrations");
    }
  }
}

// One model's trainings: the per-demonstration CLL averaged over them, and each one's mean.
struct Side {
  std::vector<std::string> paths;
  std::vector<double> per_demo;  // mean over the trainings, per demonstration
  std::vector<double> means;     // per training, mean over the demonstrations
  std::vector<Row> first;        // the first file's rows, which every other file must pair with
};

Side read_side(const std::string& list, const std::vector<Row>* reference,
               const std::string& reference_path) {
  Side side;
  side.paths = split_list(list);
  for (const auto& path : side.paths) {
    const std::vector<Row> rows = read_rows(path);
    if (reference) {
      check_pairs(*reference, reference_path, rows, path);
    } else if (side.first.empty()) {
      side.first = rows;
    } else {
      check_pairs(side.first, side.paths.front(), rows, path);
    }
    if (side.per_demo.empty()) side.per_demo.assign(rows.size(), 0.0);
    double sum = 0.0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      side.per_demo[i] += rows[i].cll / static_cast<double>(side.paths.size());
      sum += rows[i].cll;
    }
    side.means.push_back(sum / static_cast<double>(rows.size()));
  }
  return side;
}

// Mean and unbiased variance of `x` (at least two values for the variance).
std::pair<double, double> mean_var(const std::vector<double>& x) {
  const double n = static_cast<double>(x.size());
  double sum = 0.0;
  for (double v : x) sum += v;
  const double mean = sum / n;
  double squares = 0.0;
  for (double v : x) squares += (v - mean) * (v - mean);
  return {mean, x.size() > 1 ? squares / (n - 1.0) : 0.0};
}

std::string joined(const std::vector<std::string>& paths) {
  std::string out;
  for (const auto& p : paths) out += (out.empty() ? "" : ", ") + p;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr,
                 "usage: cll_paired A.csv[,A2.csv...] B.csv[,B2.csv...] [DIMS]\n"
                 "  A, B: cll_per_demo.csv of learning.EvaluateCLL nodes on the same split; "
                 "several\n"
                 "        per side (comma-separated): trainings of that model with other seeds\n"
                 "  DIMS: the weights' dimension, to report per weight dimension as well\n");
    return 2;
  }
  try {
    double dims = 0.0;
    if (argc == 4) {
      dims = static_cast<double>(to_long(argv[3], "DIMS"));
      if (dims <= 0) throw cmpflow::Error(std::string("DIMS: ") + argv[3] + " is not positive");
    }
    const Side a = read_side(argv[1], nullptr, "");
    const Side b = read_side(argv[2], &a.first, a.paths.front());
    const std::size_t ka = a.paths.size(), kb = b.paths.size();
    if ((ka == 1) != (kb == 1)) {
      throw cmpflow::Error("A has " + std::to_string(ka) + " training(s), B " + std::to_string(kb) +
                           ": the spread between trainings needs two or more on both sides "
                           "(or one on each for the paired test alone)");
    }
    std::vector<double> diff(a.per_demo.size());
    for (std::size_t i = 0; i < diff.size(); ++i) diff[i] = a.per_demo[i] - b.per_demo[i];
    const auto [mean, var] = mean_var(diff);
    const double n = static_cast<double>(diff.size());
    const double se_test = std::sqrt(var / n);
    double se = se_test;
    std::printf("A = %s\nB = %s\n", joined(a.paths).c_str(), joined(b.paths).c_str());
    if (ka == 1) {
      std::printf("A - B per demonstration: %+.4f +- %.4f nats (paired, n = %.0f)\n", mean, se, n);
    } else {
      const double var_a = mean_var(a.means).second, var_b = mean_var(b.means).second;
      const double se_seed =
          std::sqrt(var_a / static_cast<double>(ka) + var_b / static_cast<double>(kb));
      se = std::sqrt(se_seed * se_seed + se_test * se_test);
      std::printf(
          "A - B per demonstration: %+.4f +- %.4f nats (%zu and %zu trainings: +- %.4f between "
          "trainings, +- %.4f paired over n = %.0f)\n",
          mean, se, ka, kb, se_seed, se_test, n);
    }
    if (dims > 0) {
      std::printf("A - B per dimension:     %+.5f +- %.5f nats (%.0f dimensions)\n", mean / dims,
                  se / dims, dims);
    }
    std::printf("%.1f standard errors %s zero\n", se > 0 ? std::abs(mean) / se : 0.0,
                mean >= 0 ? "above" : "below");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cll_paired: %s\n", e.what());
    return 1;
  }
}
