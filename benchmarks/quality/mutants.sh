#!/usr/bin/env bash
# Mutation testing (mutmut) of the modules whose bugs would change a verdict or lose data,
# each against the tests that should catch it; prints the kill rate per module.
# Not part of the test suite (minutes per module).  Needs: pip install '.[quality]'
#   bash benchmarks/quality/mutants.sh                 # every module below
#   bash benchmarks/quality/mutants.sh stats claims    # some of them (by short name)
# Killed = a test failed, timed out or crashed under the mutant; survivors are listed with
# `mutmut show NAME` in the work folder it prints.  Equivalent mutants (a default argument
# spelled out, e.g. alternative="two-sided" dropped from a scipy call whose default it is)
# survive by construction: read each survivor before writing a test for it.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
python=${PYTHON:-python}
mutmut=${MUTMUT:-$(dirname "$(command -v "$python")")/mutmut}
declare -A FILE TESTS
FILE[stats]=benchmarks/report/stats.py;        TESTS[stats]="tests/test_stats.py tests/test_claims_figures.py tests/test_claims.py tests/test_report.py"
FILE[claims]=benchmarks/report/claims.py;      TESTS[claims]="tests/test_claims_figures.py tests/test_claims.py tests/test_report.py"
FILE[verdict]=benchmarks/report/verdict.py;    TESTS[verdict]="tests/test_claims_figures.py tests/test_claims.py tests/test_report.py tests/test_stats.py"
FILE[realtime]=benchmarks/report/realtime.py;  TESTS[realtime]="tests/test_claims_figures.py tests/test_claims.py tests/test_report.py"
FILE[misreadings]=benchmarks/report/misreadings.py; TESTS[misreadings]="tests/test_claims_figures.py tests/test_claims.py tests/test_report.py"
FILE[time_split]=benchmarks/report/time_split.py;   TESTS[time_split]="tests/test_claims_figures.py tests/test_claims.py tests/test_report.py"
FILE[paired]=benchmarks/report/paired.py;      TESTS[paired]="tests/test_claims_figures.py tests/test_claims.py tests/test_report.py tests/test_stats.py"
FILE[store]=benchmarks/harness/store.py;       TESTS[store]="tests/test_store.py tests/test_runner.py tests/test_house.py"
FILE[execute]=benchmarks/harness/execute.py;   TESTS[execute]="tests/test_runner.py tests/test_baselines.py tests/test_dynamic_kinds.py tests/test_collision_queries.py"
FILE[collision]=benchmarks/world/collision.py; TESTS[collision]="tests/test_collision_queries.py tests/test_collision.py tests/test_shapes.py tests/test_dynamic.py tests/test_metrics.py"
FILE[shapes]=benchmarks/world/shapes.py;       TESTS[shapes]="tests/test_shapes.py tests/test_collision.py"
# (tests that run `benchmark` as a subprocess cannot run under mutmut: the child does not
# find mutmut's configuration and fails, so the clean run fails and nothing is tested;
# execute.py is therefore measured by the in-process and forked-runner tests only)
# (the shipped example's golden report is deselected: it does not match when rendered from
# mutmut's copy of the tree under mutants/, so the clean run would fail and nothing run)
names=("$@")
[ ${#names[@]} -eq 0 ] && names=(stats claims verdict realtime misreadings time_split paired store execute collision shapes)
for name in "${names[@]}"; do
  file=${FILE[$name]:?unknown module $name}
  work=$(mktemp -d)
  git -C "$repo" archive HEAD | tar -x -C "$work"
  tests=$(printf '"%s", ' ${TESTS[$name]})
  cat >> "$work/pyproject.toml" <<CFG

[tool.mutmut]
source_paths = ["benchmarks/"]
only_mutate = ["$file"]
pytest_add_cli_args = ["-n", "0", "-p", "no:cacheprovider", "-x", "--no-cov", "--deselect", "tests/test_report.py::test_the_shipped_example_report_regenerates_from_its_runs"]
pytest_add_cli_args_test_selection = [${tests%, }]
also_copy = ["potplan/", "baselines/", "scenes/", "examples/"]
CFG
  (cd "$work" && "$mutmut" run >/dev/null 2>&1 || true)
  (cd "$work" && "$mutmut" results --all true 2>/dev/null) | awk -v m="$file" -v w="$work" '
    { s = $NF; n[s]++; total++ }
    END { k = n["killed"] + n["timeout"] + n["segfault"];
          printf "%-34s %4d mutants  %4d killed  %3d survived  %5.1f%%  (%s)\n",
                 m, total, k, n["survived"], total ? 100 * k / total : 0, w }'
done
