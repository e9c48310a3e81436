# auvsim tape 1
# stern-plane step 5 deg (dive) at 5 s
init u=1.5 z=20 rpm=1193.662
5.0 stern=5
end 40.0
