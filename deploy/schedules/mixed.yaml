# The default soak cycle (auvsim soak): every link, in turn, nominal -> harsh -> burst loss ->
# blackout, each followed by the scenario's own link (ideal) so that the recovery after each
# degradation is measured against the undisturbed formation. The cycle starts after 60 s of
# the scenario's own link and lasts 17 min of sim time; a 1 h soak runs it 3.5 times.
# Profiles: deploy/profiles/.
start_s: 60
cycle:
  - {profile: nominal, duration_s: 180}
  - {profile: ideal, duration_s: 120}
  - {profile: harsh, duration_s: 120}
  - {profile: ideal, duration_s: 180}
  - {profile: burst_loss, duration_s: 120}
  - {profile: ideal, duration_s: 120}
  - {profile: blackout, duration_s: 30}
  - {profile: ideal, duration_s: 150}
