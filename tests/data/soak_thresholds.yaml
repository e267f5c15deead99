# Thresholds of the short soak in the test suite: the formation limits of the default soak,
# but a deadline-miss rate loose enough for a loaded 2-core CI machine running other tests.
phase_rms_m: {default: 1.5, nominal: 3.0, blackout: 25.0}
phase_max_m: {default: 3.0, nominal: 6.0, blackout: 50.0}
recovery_time_s: 40
unintended_losses: 0
deadline_miss_rate: 0.05
processes_died: 0
memory_growth_kb_per_hour: 1000000
