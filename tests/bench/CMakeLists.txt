# stewart-bench: timing of the model and the plant (Google Benchmark).
# Run: build/default/bin/stewart-bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
add_executable(stewart-bench model_bench.cpp)
target_link_libraries(stewart-bench PRIVATE stewart::model stewart::sim benchmark::benchmark benchmark::benchmark_main)
stewart_warnings(stewart-bench)
