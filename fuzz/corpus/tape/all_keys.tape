# auvsim tape 1
init x=1 y=-2 z=3 phi=10 theta=-20 psi=30 u=1.5 v=0.1 w=-0.2 p=1 q=2 r=3 rudder=5 stern=-3 bow_port=1 bow_stbd=2 rpm=900
0.5 bow=3
1e-3 rudder=-10 # c
2 rpm=1200 stern=4
end 10
