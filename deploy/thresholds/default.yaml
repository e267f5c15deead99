# Pass/fail thresholds of the default soak (auvsim soak). Pair errors are the worst pair's
# error norm |eta1_f - eta1_l - d| after the start-up transient; the paper scenario's steady
# value with an ideal 100 Hz link is 0.68 m (the closed-form lag of (21)-(22) plus rho).
phase_rms_m:              # RMS within a phase, per profile name ("baseline": the scenario's own)
  default: 1.5
  harsh: 4.0
  burst_loss: 3.0
  blackout: 25.0          # 30 s without information at ~1.1 m/s: the error grows ~1 m/s
phase_max_m:
  default: 3.0
  harsh: 10.0
  burst_loss: 6.0
  blackout: 50.0
recovery_time_s: 60       # after each degraded phase, back within 1.25 x the baseline RMS
unintended_losses: 0      # samples lost on local legs (agent <-> emulator): must be none
deadline_miss_rate: 0.001 # overrun ticks / all ticks, over every agent
processes_died: 0
memory_growth_kb_per_hour: 16384  # RSS growth of any process, per hour of wall time
