// cll_paired A.csv B.csv [DIMS]: the paired difference of two models' conditional log-likelihoods
// on the same demonstrations, from the cll_per_demo.csv files learning.EvaluateCLL writes (header
// "index,task,cll"; one row per demonstration of the split). The two models were scored on the
// same demonstrations, so the difference per demonstration removes what the demonstrations share
// (some are hard for every model) and its standard error is far smaller than the two unpaired
// ones: the test of "model A at least matches model B" that Table 1's columns need.
// Prints mean(A - B) with its standard error, per demonstration and, with DIMS (the weights'
// dimension), per weight dimension, and how many standard errors it is from zero.
// Exit codes: 0 done, 1 bad input (a file that cannot be read, a malformed row, rows that do not
// pair up), 2 bad usage.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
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

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr,
                 "usage: cll_paired A.csv B.csv [DIMS]\n"
                 "  A, B: cll_per_demo.csv of two learning.EvaluateCLL nodes on the same split\n"
                 "  DIMS: the weights' dimension, to report per weight dimension as well\n");
    return 2;
  }
  try {
    double dims = 0.0;
    if (argc == 4) {
      dims = static_cast<double>(to_long(argv[3], "DIMS"));
      if (dims <= 0) throw cmpflow::Error(std::string("DIMS: ") + argv[3] + " is not positive");
    }
    const std::vector<Row> a = read_rows(argv[1]);
    const std::vector<Row> b = read_rows(argv[2]);
    if (a.size() != b.size()) {
      throw cmpflow::Error(std::string(argv[1]) + " has " + std::to_string(a.size()) + " rows, " +
                           argv[2] + " " + std::to_string(b.size()) +
                           ": not scored on the same demonstrations");
    }
    double sum = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i].index != b[i].index || a[i].task != b[i].task) {
        throw cmpflow::Error("row " + std::to_string(i + 1) + ": demonstration " +
                             std::to_string(a[i].index) + " (task " + std::to_string(a[i].task) +
                             ") in " + argv[1] + " but " + std::to_string(b[i].index) + " (task " +
                             std::to_string(b[i].task) + ") in " + argv[2] +
                             ": not scored on the same demonstrations");
      }
      sum += a[i].cll - b[i].cll;
    }
    const double n = static_cast<double>(a.size());
    const double mean = sum / n;
    double squares = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const double d = a[i].cll - b[i].cll - mean;
      squares += d * d;
    }
    const double se = std::sqrt(squares / (n - 1.0) / n);
    std::printf("A = %s\nB = %s\n", argv[1], argv[2]);
    std::printf("A - B per demonstration: %+.4f +- %.4f nats (paired, n = %.0f)\n", mean, se, n);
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
