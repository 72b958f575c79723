# wallfollow tune: best of 40 trials (trial 37, objective 0.9802)
# controller dvw-plus, profile paper-robot, worlds scene1 corridor u_turn pillar curved, seeds [0]
# use: wallfollow run --controller dvw-plus --profile paper-robot --params best_params.yaml
fit_range_m: 2.7807895979626402
front_clip_m: 4.414401184500556
strategies:
  derivative:
    gain_dt_s: 0.1
    kind: rate
    tau_s: 0.1
  fit:
    kind: ols
  lost_wall:
    approach_v_mps: 0.3
    arc_radius_m: 0.8
    arc_v_mps: 0.5
    hold_s: 0.3
    kind: arc
    timeout_s: 8.0
    turn_w_radps: 0.6
  measure:
    edge_ratio: 1.5
    edge_reach_d_wall: 1.5
    end_on_deg: 45.0
    kind: nearest
    lookahead_m: 0.4490474823847861
    lookahead_s: 0.24582176737171657
    window_beams: 6
    window_m: 0.3415829472955571
  speed:
    accel_mps2: 1.5
    blocked_turn_w_radps: 0.5
    cone_deg: 75.0
    decel_mps2: 1.5
    half_width_m: 0.2973671311545224
    kind: clearance
    lat_accel_mps2: 2.6552159922916925
    ttc_s: 0.6452395269390521
  steer:
    k_d_per_m2: 2.8412960815270503
    k_theta_per_s: 0.43334076931893356
    kind: fixed
    v_ref_mps: 1.0
