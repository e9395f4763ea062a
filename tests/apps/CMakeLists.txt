# apps/cll_paired on hand-made cll_per_demo.csv files: the paired mean and standard error of a
# known sample (differences 0.5, 0.5, 1.0, 0.0: mean 0.5, s.e. sqrt(0.5 / 3 / 4) = 0.2041), and
# each bad input a clear error naming the file and the line.
set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cll_paired_known_sample COMMAND cll_paired ${data}/a.csv ${data}/b.csv 2)
set_tests_properties(cll_paired_known_sample PROPERTIES PASS_REGULAR_EXPRESSION
  "per demonstration: \\+0\\.5000 \\+- 0\\.2041 nats \\(paired, n = 4\\)\nA - B per dimension: +\\+0\\.25000 \\+- 0\\.10206 nats \\(2 dimensions\\)\n2\\.4 standard errors above zero")
add_test(NAME cll_paired_usage COMMAND cll_paired ${data}/a.csv)
set_tests_properties(cll_paired_usage PROPERTIES PASS_REGULAR_EXPRESSION "usage: cll_paired")
add_test(NAME cll_paired_missing_file COMMAND cll_paired ${data}/a.csv ${data}/no-such.csv)
set_tests_properties(cll_paired_missing_file PROPERTIES PASS_REGULAR_EXPRESSION
  "no-such.csv: cannot be read")
add_test(NAME cll_paired_unpaired_rows COMMAND cll_paired ${data}/a.csv ${data}/other_tasks.csv)
set_tests_properties(cll_paired_unpaired_rows PROPERTIES PASS_REGULAR_EXPRESSION
  "row 2: demonstration 1 \\(task 3\\) in .*a.csv but 1 \\(task 4\\) in .*other_tasks.csv: not scored on the same demonstrations")
add_test(NAME cll_paired_not_a_number COMMAND cll_paired ${data}/a.csv ${data}/not_a_number.csv)
set_tests_properties(cll_paired_not_a_number PROPERTIES PASS_REGULAR_EXPRESSION
  "not_a_number.csv:3: 'nan' is not a finite number")
add_test(NAME cll_paired_wrong_header COMMAND cll_paired ${data}/wrong_header.csv ${data}/a.csv)
set_tests_properties(cll_paired_wrong_header PROPERTIES PASS_REGULAR_EXPRESSION
  "wrong_header.csv:1: expected the header 'index,task,cll'")
