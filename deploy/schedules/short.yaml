# A short cycle for the soak in the default test suite: 20 s nominal acoustic link, 30 s of the
# scenario's own link, 15 s blackout, 35 s of the scenario's link, after 40 s.
start_s: 40
cycle:
  - {profile: nominal, duration_s: 20}
  - {profile: ideal, duration_s: 30}
  - {profile: blackout, duration_s: 15}
  - {profile: ideal, duration_s: 35}
