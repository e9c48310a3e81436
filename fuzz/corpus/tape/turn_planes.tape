# auvsim tape 1
# diving turn, then climbing turn with bow and stern planes
init u=1.5 z=20 rpm=1193.662
5.0 rudder=15 stern=5
25.0 stern=-5 bow=5
40.0 rudder=-10 stern=0 bow_port=8 bow_stbd=-8
end 60.0
