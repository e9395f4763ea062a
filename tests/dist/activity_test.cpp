// RunOptions::on_activity, the executor's hook for the heartbeat: called as each task starts,
// naming the node, its type and the task (or tick).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <mutex>

#include "cmpflow/session.hpp"

TEST(OnActivity, NamesEveryNodeAndTick) {
  cmpflow::Session s;
  const auto g = s.check_text(R"(cmpflow: 1
name: activity
nodes:
  range: {type: examples.Range, params: {count: 3}}
  summary: {type: examples.Summary, inputs: {x: range.x}}
)");
  std::mutex mu;
  std::vector<std::string> seen;
  cmpflow::RunOptions o;
  o.on_activity = [&](const std::string& a) {
    std::lock_guard<std::mutex> lock(mu);
    seen.push_back(a);
  };
  const auto r = s.run(g, o);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_THAT(seen, testing::Contains("node 'range' (examples.Range, open)"));
  EXPECT_THAT(seen, testing::Contains("node 'summary' (examples.Summary, tick 2)"));
}
