# Fixture: a text where a number belongs.
name: bad_wrong_type
sound_speed_mps: fast
