# auvsim tape 1
# head-on at full speed into the pool's south (end) wall
init z=1.2 psi=180 u=1.885 rpm=1500
end 20
