# tire_node parameters for a four-wheel passenger car with the shipped tyre on every wheel.
# Keyed /** so it applies whatever the node is named. Doubles are written with a '.'.
/**:
  ros__parameters:
    wheels: [front_left, front_right, rear_left, rear_right]
    rate_hz: 100.0            # the report's 0.01 s
    substep_s: 0.001          # model step; each tick runs all substeps of the elapsed time
    model: transient          # or steady
    relaxation: auto          # pac2002 (eq. 26-27) if the file has PTX/PTY, else pacejka (28-29)
    road_height: 0.0
    friction_scale: 1.0
    input_timeout_s: 0.5
    load_source: deflection   # or 'topic': prescribed on wheels/<w>/load
    world_frame: odom
    input_reliability: best_effort   # matches reliable and best-effort publishers
    front_left:
      tir: default_car.tir
      side: left
      frame: front_left
    front_right:
      tir: default_car.tir
      side: right
      frame: front_right
    rear_left:
      tir: default_car.tir
      side: left
      frame: rear_left
    rear_right:
      tir: default_car.tir
      side: right
      frame: rear_right
