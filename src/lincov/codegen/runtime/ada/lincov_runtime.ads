--  lincov_runtime.ads: the fixed part of every program lincov generates in Ada
--  (results file, celestial mechanics, trajectory tables, PSD check, messages).
--  Semantics: lincov docs/SEMANTICS.md; the same kernels as lincov's C target.
with Ada.Numerics.Long_Elementary_Functions;
with Interfaces;

package Lincov_Runtime is

   type Vec3 is array (1 .. 3) of Long_Float;
   type Mat3 is array (1 .. 3, 1 .. 3) of Long_Float;
   type Matrix is array (Positive range <>, Positive range <>) of Long_Float;
   type Real_Array is array (Natural range <>) of Long_Float;
   type Index_Array is array (Positive range <>) of Natural;
   type Real_Array_Access is access Real_Array;
   type Name_Access is access constant String;
   type Name_Array is array (Positive range <>) of Name_Access;

   --  ---- stopping the program: Fail prints Message on stderr, then raises Stop;
   --  the main procedure discards the results file and exits with Exit_Code
   Stop : exception;
   Exit_Code : Integer := 0;
   procedure Fail (Status : Integer; Message : String);
   procedure Progress (Fraction : Long_Float);  --  "progress %.4f" on stderr
   procedure Progress_Done;                     --  "progress 1"
   function Image_G9 (X : Long_Float) return String;  --  C's "%.9g"

   --  ---- results file (little-endian, see lincov/results/binary.py)
   --  the file is written as PATH.tmp and renamed to PATH when complete
   procedure Open_Results (Path : String);
   procedure Close_Results;   --  flushes, closes and renames PATH.tmp to PATH
   procedure Discard_Results; --  closes (if open) and deletes PATH.tmp
   procedure Put_Raw (S : String);  --  bytes, no length
   procedure Put_Count (V : Natural);  --  as u64
   procedure Put_Index (V : Natural);  --  as u32
   procedure Put_Flag (B : Boolean);   --  as u8 0/1
   procedure Put_U8 (V : Interfaces.Unsigned_8);
   procedure Put_U32 (V : Interfaces.Unsigned_32);
   procedure Put_U64 (V : Interfaces.Unsigned_64);
   procedure Put_F64 (X : Long_Float);
   procedure Put_NaN;
   procedure Put_Str (S : String);
   procedure Put_Tag (C : Character);

   --  ---- celestial bodies (thesis 2.1.1: single body at the inertial origin)
   type Celestial_Body is record
      Mu, Radius : Long_Float;
      W : Vec3;
      J2 : Long_Float;
      J2_On : Boolean;
      Pole : Vec3;
   end record;
   function Gravity (B : Celestial_Body; R : Vec3) return Vec3;
   function Hermite (T0, T1 : Long_Float; Y0, Dy0, Y1, Dy1 : Vec3; T : Long_Float) return Vec3;
   function Body_To_Inertial (B : Celestial_Body; T : Long_Float) return Mat3;
   function Cross (A, B : Vec3) return Vec3;
   function Rotate (R : Mat3; X : Vec3) return Vec3;

   --  ---- orbiter: one classical RK4 step of r' = v, v' = g(r) per simulation step
   type Orbit is record
      Center : Celestial_Body;
      R0, V0, A0, R1, V1, A1 : Vec3;
   end record;
   procedure Orbit_Step (O : in out Orbit; H : Long_Float);
   procedure Orbit_Advance (O : in out Orbit);
   --  (an orbiter is in free fall: its specific force S is 0)
   procedure Orbit_At (O : Orbit; Stage : Natural; T0, T1, T : Long_Float; R, V, A : out Vec3);

   --  ---- tabulated trajectory, read at start from a text file beside the program
   type Vec3_Array is array (Natural range <>) of Vec3;
   type Vec3_Array_Access is access Vec3_Array;
   type Table is record
      N, K : Natural := 0;
      T : Real_Array_Access;
      R, V, A : Vec3_Array_Access;
   end record;
   procedure Table_Read (Tb : in out Table; Path : String; Expected : Positive);
   procedure Table_At (Tb : in out Table; T : Long_Float; R, V, A : out Vec3);

   --  ---- PSD check at an output time (SEMANTICS.md "Output"): 0 when E passes,
   --  else the state whose block is named in the numerical failure
   function Failing_State
     (E : Matrix; State_Group, Group_First, Group_Last : Index_Array) return Natural;

   --  ---- the rank-k product of a blocked update (SEMANTICS.md "Blocked updates"):
   --  A (I, J) := A (I, J) + sum over L in 1 .. Stop - 1 of G (L, I) * M (L, J), for J >= I
   --  (the terms added in the order L = 1, 2, ...), then A (J, I) := A (I, J): the lower
   --  triangle is the upper one's mirror image, bit for bit (Termwise: M = -G, the terms
   --  themselves symmetric)
   procedure Rank_K_Symmetric (A : in out Matrix; Stop : Positive; G, M : Matrix; Termwise : Boolean);
   --  Y (Row) := sum over Q in 0 .. Stop - 2 of B (B'First + Q) * X (Idx (Idx'First + Q)) (rows; the
   --  terms in that order, from 0)
   procedure Rows_Times (Y : in out Matrix; Row : Positive; X : Matrix; Idx : Index_Array; B : Real_Array; Stop : Positive);
   --  Y (R) := sum over M in 1 .. Stop - 1 (Lower: C lower triangular, M in 1 .. R) of
   --  C (R, M) * X (M) for R in 1 .. Stop - 1 (rows; the terms in that order, from 0)
   procedure Block_Rows_Combine (Y : in out Matrix; Stop : Positive; C, X : Matrix; Lower : Boolean);

   --  directory of the running program ("." when started without one)
   function Program_Directory return String;

   --  ---- elementary functions for the generated expressions
   function Sqrt (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Sqrt;
   function Exp (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Exp;
   function Log (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Log;
   function Sin (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Sin;
   function Cos (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Cos;
   function Tan (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Tan;
   function Arcsin (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Arcsin;
   function Arccos (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Arccos;
   function Arctan (X : Long_Float) return Long_Float is (Ada.Numerics.Long_Elementary_Functions.Arctan (X));
   function Sinh (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Sinh;
   function Cosh (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Cosh;
   function Tanh (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Tanh;
   function Arcsinh (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Arcsinh;
   function Arccosh (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Arccosh;
   function Arctanh (X : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions.Arctanh;
   function "**" (Left, Right : Long_Float) return Long_Float renames Ada.Numerics.Long_Elementary_Functions."**";

   function Is_Finite (X : Long_Float) return Boolean is (abs X <= Long_Float'Last);
   function Atan2 (Y, X : Long_Float) return Long_Float;  --  C's atan2 (0, 0) = 0

end Lincov_Runtime;
