# auvsim tape 1
# zig-zag: rudder +-15 deg every 10 s
init u=1.5 z=20 rpm=1193.662
5.0 rudder=15
15.0 rudder=-15
25.0 rudder=15
35.0 rudder=-15
45.0 rudder=15
55.0 rudder=0
end 60.0
