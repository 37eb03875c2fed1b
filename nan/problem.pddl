(define (problem two_bins-problem)
 (:domain two_bins-domain)
 (:objects
   tray1 tray2 mug block - movable
   table1 - surface
   tray_bin waste_bin - container
   l_gripper sponge - tool
 )
 (:init
              (can_wipe sponge table1)
              (hand_empty l_gripper)
              (can_grasp l_gripper tray1)
              (on_table tray1 table1)
              (ready tray1)
              (can_grasp l_gripper tray2)
              (on_table tray2 table1)
              (depends tray2 tray1)
              (can_grasp l_gripper mug)
              (on_table mug table1)
              (ready mug)
              (can_grasp l_gripper block)
              (on_table block table1)
              (ready block)
              (dirty table1)
 )
 (:goal (and 
           (in_bin tray1 tray_bin)
           (in_bin tray2 tray_bin)
           (in_bin mug waste_bin)
           (in_bin block waste_bin)
        )
 )
)
