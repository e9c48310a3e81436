# auvsim tape 1
# level at full speed into a rock face of the bay (slope 0.61, 282 m deep) 12 m ahead
init x=-1278.8 y=-11432.3 z=281.86 psi=156.3 u=1.885 rpm=1500
end 20
