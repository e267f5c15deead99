# Pass/fail thresholds of the default soak (auvsim soak, deploy/schedules/mixed.yaml): the
# budgets of a healthy run. Pair errors are the worst pair's error norm |eta1_f - eta1_l - d|
# after the start-up transient; the paper scenario's steady value with an ideal 100 Hz link is
# 0.68 m (the closed-form lag of (21)-(22) plus rho).
#
# The per-profile budgets are set about 1.5 x above what the in-process engine gives for this
# schedule (auvsim soak ... --in-process, seeds 1-3, 3-4 cycles each; worst case in brackets):
# a distributed run that exceeds them behaves worse than the model says it should. They are
# NOT a claim that the formation survives: under `harsh` it does not (worst pair 13-36 m RMS),
# nor, by the 2 m tolerance, under `nominal` (2.4-2.5 m). deploy/thresholds/paper_tolerance.yaml
# judges that question instead.
phase_rms_m:              # RMS within a phase, per profile name ("baseline": the scenario's own)
  default: 1.0            # baseline [0.692]
  nominal: 3.75           # [2.52]
  harsh: 55.0             # [36.1]
  burst_loss: 9.5         # [6.2]
  blackout: 29.0          # [19.3]: 30 s without information at ~1.1 m/s
phase_max_m:
  default: 1.5            # baseline, measured from the recovery on [1.00]
  nominal: 5.25           # [3.52]
  harsh: 95.0             # [64.3]
  burst_loss: 26.0        # [17.4]
  blackout: 50.0          # [33.4]
recovery_time_s: 60       # back within 1.25 x the baseline RMS: [nominal 5.1, harsh 32.4,
                          # burst_loss 6.4, blackout 15.2]
unintended_losses: 0      # samples lost on local legs (agent <-> emulator): must be none
deadline_miss_rate: 0.001 # overrun ticks / all ticks, over every agent
processes_died: 0
memory_growth_kb_per_hour: 16384  # RSS growth of any process per hour of wall time (slope over
                                  # the second half of the run)
