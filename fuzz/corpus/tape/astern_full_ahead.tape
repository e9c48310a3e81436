# auvsim tape 1
# bay regression: backing at 0.5 m/s, then full ahead with full dive planes, 140 m deep
init u=-0.5 z=140 theta=1.2 psi=-72 rpm=1500 stern=20 bow_port=-20 bow_stbd=-20
end 30.0
