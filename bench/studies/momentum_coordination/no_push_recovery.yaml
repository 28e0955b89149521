# Controller configuration over pa45's: the standing push-recovery mode off, so the angular-momentum task is
# not let go during a push and momentum coordination's reference reaches the WBC (stand_push_limit.yaml).
push_recovery:
  enabled: false
