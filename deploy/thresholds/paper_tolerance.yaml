# The question the product asks: does the formation survive? Every phase is held to the
# scenario's convergence tolerance (metrics.tolerance_m = 2 m, the sweep's limit) on the worst
# pair's error, except the blackout, during which nothing can be known (it is judged by its
# recovery). With the mixed schedule the paper's controller (hold) fails this under nominal,
# harsh and burst_loss: see docs/soak/README.md.
phase_rms_m:
  default: 2.0
  blackout: 1000.0
phase_max_m:
  default: 2.0
  blackout: 1000.0
recovery_time_s: 60
unintended_losses: 0
deadline_miss_rate: 0.001
processes_died: 0
memory_growth_kb_per_hour: 16384
