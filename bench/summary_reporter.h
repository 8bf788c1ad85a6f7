// The console reporter every benchmark here uses: Google Benchmark's own
// output, plus each benchmark's median kept for the summary line its
// executable prints last.
#pragma once

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <map>
#include <string>
#include <vector>

namespace peabody::bench {

class SummaryReporter : public benchmark::ConsoleReporter {
public:
    // Colour only on a terminal: a replaced reporter does not see --benchmark_color.
    SummaryReporter() : ConsoleReporter(::isatty(1) ? OO_Color : OO_None) {}
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& run : runs)
            if (run.aggregate_name == "median" && !run.error_occurred)
                median_s[run.run_name.function_name] =
                    run.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
        ConsoleReporter::ReportRuns(runs);
    }
    std::map<std::string, double> median_s;  // by benchmark name, in seconds
};

}  // namespace peabody::bench
