# Sourced by the shell benchmarks: the load average before and after a run,
# and a flag above 1.5 (a loaded machine flatters the ratios to peers that
# use every core; bench/load_average.py says the same for the Python ones).
load_now() { cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo "?"; }
load_start() { LOAD_BEFORE=$(load_now); }
load_report() {
  local after
  after=$(load_now)
  echo "load average before $LOAD_BEFORE, after $after$(awk -v a="$LOAD_BEFORE" -v b="$after" \
    'BEGIN { if (a > 1.5 || b > 1.5) print " (above 1.5: a loaded machine; the ratios to multi-threaded peers are flattered)" }')"
}
