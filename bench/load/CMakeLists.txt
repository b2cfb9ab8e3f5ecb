# bench/load: cfdtiles-serve under wrk, idle/slowloris connections and SIGTERM under load
# (run.sh prints the figures). bench_load_slowloris holds N half-sent requests open while a
# normal client measures its latency.
add_executable(bench_load_slowloris slowloris.cpp)
target_link_libraries(bench_load_slowloris PRIVATE Threads::Threads cfdtiles_warnings)
