# auvsim tape 1
# coupled start: initial roll, sideslip, rates and deflected actuators
init u=1.5 v=0.1 w=-0.05 z=20 phi=10 theta=5 psi=30 p=5 q=-2 r=3 rudder=5 stern=-3 bow_port=4 bow_stbd=-4 rpm=1193.662
10.0 rudder=-10 bow=0
30.0 rudder=0 stern=0
end 45.0
