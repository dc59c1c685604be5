name: asimo
urdf: asimo.urdf
collision: asimo.collision.yaml
effectors: [l_hand]
