# apps/cll_paired on hand-made cll_per_demo.csv files: the paired mean and standard error of a
# known sample (differences 0.5, 0.5, 1.0, 0.0: mean 0.5, s.e. sqrt(0.5 / 3 / 4) = 0.2041), and
# each bad input a clear error naming the file and the line. With two trainings a side (a, a2
# against b, b2): the averaged differences 0.75, 1.25, 1.0, 1.0 (mean 1.0, paired s.e.
# sqrt(0.125 / 3 / 4) = 0.1021), the trainings' means 2.5, 3.5 against 2.0, 2.0 (Welch s.e.
# sqrt(0.5 / 2 + 0 / 2) = 0.5), together sqrt(0.25 + 0.1021^2) = 0.5103.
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
add_test(NAME cll_paired_trainings COMMAND cll_paired ${data}/a.csv,${data}/a2.csv
  ${data}/b.csv,${data}/b2.csv 2)
set_tests_properties(cll_paired_trainings PROPERTIES PASS_REGULAR_EXPRESSION
  "per demonstration: \\+1\\.0000 \\+- 0\\.5103 nats \\(2 and 2 trainings: \\+- 0\\.5000 between trainings, \\+- 0\\.1021 paired over n = 4\\)\nA - B per dimension: +\\+0\\.50000 \\+- 0\\.25516 nats \\(2 dimensions\\)\n2\\.0 standard errors above zero")
add_test(NAME cll_paired_one_training_against_two COMMAND cll_paired ${data}/a.csv
  ${data}/b.csv,${data}/b2.csv)
set_tests_properties(cll_paired_one_training_against_two PROPERTIES PASS_REGULAR_EXPRESSION
  "A has 1 training\\(s\\), B 2: the spread between trainings needs two or more on both sides")
add_test(NAME cll_paired_trainings_unpaired COMMAND cll_paired ${data}/a.csv,${data}/a2.csv
  ${data}/b.csv,${data}/other_tasks.csv)
set_tests_properties(cll_paired_trainings_unpaired PROPERTIES PASS_REGULAR_EXPRESSION
  "row 2: demonstration 1 \\(task 3\\) in .*a.csv but 1 \\(task 4\\) in .*other_tasks.csv: not scored on the same demonstrations")
add_test(NAME cll_paired_empty_name COMMAND cll_paired ${data}/a.csv, ${data}/b.csv)
set_tests_properties(cll_paired_empty_name PROPERTIES PASS_REGULAR_EXPRESSION
  "an empty file name in the list")
