# auvsim tape 1
# head-on at full speed into the pool's west (side) wall
init z=1.2 psi=-90 u=1.885 rpm=1500
end 15
