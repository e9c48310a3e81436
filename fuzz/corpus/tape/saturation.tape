# auvsim tape 1
# saturation: commands beyond the fin and rpm limits (forces use the clamped values)
init u=1.5 z=20 rpm=1193.662
3.0 rudder=30 stern=-25 rpm=2000
20.0 rudder=-30 stern=25 bow=-40
30.0 rudder=0 stern=0 bow=0 rpm=1193.662
end 45.0
