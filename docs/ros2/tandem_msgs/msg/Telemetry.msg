# One tick of Tandem's 2 ms control loop, as Tandem publishes it on
# <namespace>/telemetry (docs/ros2.md). Frames and units as in the
# REST records (docs/server.md): {B} is the robot's body frame.
std_msgs/Header header   # stamp: the tick's time (Unix); frame_id: base_link
uint64 seq               # grid index of the tick
float64 t                # the tick's scheduled time since the server started (s)
float64 dt               # the dt the tick integrated over (s)
float64[3] v             # commanded velocity (m/s, m/s, rad/s) in {B}
float64[3] u_h           # the person's wrench (N, N, N m) in {B}
float64[4] f             # chamber forces f_1..f_4 (N)
float64 f_m              # margin f_m (N)
float64 f_min            # chamber-force floor (N)
float64 w                # barrier potential W (J)
float64 dw_dfm           # dW/df_m
float64 f_v              # BAP torque (N m)
float64[4] f_hat         # predicted chamber forces (N)
float64 f_hat_m          # their margin (N)
float64 zeta             # damping factor
float64 power            # v . u_h (W)
float64 energy           # E (J)
float64[3] pose          # controller pose x, y, theta (m, m, rad)
float64[3] robot_pose    # the robot's reported pose x, y, theta
float64[3] robot_velocity # the robot's reported body velocity in {B}
string control           # idle | running | manual | estopped | detached
string fault             # the tick's worst fault (sensor_stale, ...); empty: none
string verdict           # accepted | rejected: REASON FIELD | implausible: REASON FIELD
string robot_link        # the robot link's status
string sensor_link       # the sensor link's status
string damping_mode      # damping mode in force
string bap_mode          # paper | predictive
bool bap                 # barrier on
bool shadow              # shadow mode: the robot was sent only the stand command
bool detached            # the object left the cup (latched)
bool cup_detached        # the backend's own detachment signal this tick
bool barrier_violated    # f_m <= 0
bool sample_fresh        # a new sensor sample arrived for this tick
float64 sample_age_s     # age of the held sensor sample (s); NaN before the first
float64 state_age_s      # age of the robot state seen (s); NaN before the first
uint64 cmd_seq           # the last operator command the loop had processed
uint64 params_seq        # the command whose parameter set was in force
uint64 skipped           # grid periods skipped before this tick
uint64 estop_seq         # the latest e-stop press's number; 0: none yet
string estop_source      # its source (dashboard, foxglove, ros2, ...); empty: none
