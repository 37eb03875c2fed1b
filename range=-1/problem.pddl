(define (problem table_cleaning-problem)
 (:domain table_cleaning-domain)
 (:objects
   tray1 tray2 mug - movable
   table1 - surface
   bin1 - container
   l_gripper sponge - tool
 )
 (:init
              (can_wipe sponge table1)
              (hand_empty l_gripper)
              (can_grasp l_gripper tray1)
              (on_table tray1 table1)
              (ready tray1)
              (needs_clearing tray1 table1)
              (can_grasp l_gripper tray2)
              (on_table tray2 table1)
              (depends tray2 tray1)
              (needs_clearing tray2 table1)
              (can_grasp l_gripper mug)
              (on_table mug table1)
              (depends mug tray2)
              (needs_clearing mug table1)
              (dirty table1)
 )
 (:goal (and 
           (in_bin tray1 bin1)
           (in_bin tray2 bin1)
           (in_bin mug bin1)
           (clean table1)
        )
 )
)
