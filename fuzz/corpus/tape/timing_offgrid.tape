# auvsim tape 1
# timing: events off the dt grid, no end line (duration = last event + 10 s)
init u=1.5 z=20 rpm=1193.662
5.003 rudder=12
12.5 stern=4 bow=-3
20.0049 rudder=-8 rpm=1000
27.4 stern=0 bow=0
