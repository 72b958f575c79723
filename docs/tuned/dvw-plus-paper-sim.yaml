# wallfollow tune: best of 40 trials (trial 36, objective 0.9700)
# controller dvw-plus, profile paper-sim, worlds scene1 corridor u_turn pillar curved, seeds [0]
# use: wallfollow run --controller dvw-plus --profile paper-sim --params best_params.yaml
fit_range_m: 2.094158135738132
front_clip_m: 2.7181693464119014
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
    lookahead_m: 0.5125729140676455
    lookahead_s: 0.3177952450372509
    window_beams: 6
    window_m: 0.3883113005990152
  speed:
    accel_mps2: 1.5
    blocked_turn_w_radps: 0.5
    cone_deg: 75.0
    decel_mps2: 1.5
    half_width_m: 0.2644795860947888
    kind: clearance
    lat_accel_mps2: 2.3300313905359014
    ttc_s: 0.774115772779171
  steer:
    k_d_per_m2: 2.376728147613905
    k_theta_per_s: 0.7497282521611013
    kind: fixed
    v_ref_mps: 1.0
