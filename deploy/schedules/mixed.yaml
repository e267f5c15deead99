# The default soak cycle (auvsim soak): every link, in turn, nominal -> harsh -> nominal ->
# burst loss -> nominal -> blackout, after 60 s of the scenario's own link. One cycle lasts
# 16 min of sim time; a 1 h soak runs it 3.7 times. Profiles: deploy/profiles/.
start_s: 60
cycle:
  - {profile: nominal, duration_s: 180}
  - {profile: harsh, duration_s: 120}
  - {profile: nominal, duration_s: 180}
  - {profile: burst_loss, duration_s: 120}
  - {profile: nominal, duration_s: 180}
  - {profile: blackout, duration_s: 30}
  - {profile: ideal, duration_s: 150}
