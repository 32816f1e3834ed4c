with Ada.Command_Line;
with Ada.Directories;
with Ada.Long_Float_Text_IO;
with Ada.Streams.Stream_IO;
with Ada.Text_IO;
with Ada.Unchecked_Conversion;
with Ada.Unchecked_Deallocation;

package body Lincov_Runtime is

   use type Interfaces.Unsigned_32;
   use type Interfaces.Unsigned_64;

   procedure Fail (Status : Integer; Message : String) is
   begin
      Ada.Text_IO.Put_Line (Ada.Text_IO.Standard_Error, Message);
      Exit_Code := Status;
      raise Stop;
   end Fail;

   function Fixed_Image (X : Long_Float; Aft : Natural) return String is
      Buf : String (1 .. 400);
   begin
      Ada.Long_Float_Text_IO.Put (Buf, X, Aft => Aft, Exp => 0);
      for I in Buf'Range loop
         if Buf (I) /= ' ' then
            return Buf (I .. Buf'Last);
         end if;
      end loop;
      return Buf;
   end Fixed_Image;

   procedure Progress (Fraction : Long_Float) is
   begin
      Ada.Text_IO.Put_Line (Ada.Text_IO.Standard_Error, "progress " & Fixed_Image (Fraction, 4));
      Ada.Text_IO.Flush (Ada.Text_IO.Standard_Error);
   end Progress;

   procedure Progress_Done is
   begin
      Ada.Text_IO.Put_Line (Ada.Text_IO.Standard_Error, "progress 1");
      Ada.Text_IO.Flush (Ada.Text_IO.Standard_Error);
   end Progress_Done;

   --  C's "%.9g": 9 significant digits, fixed notation for exponents -4 .. 8,
   --  scientific otherwise, trailing zeros removed
   function Image_G9 (X : Long_Float) return String is
      function Strip (S : String) return String is
         Last : Natural := S'Last;
         Point : Boolean := False;
      begin
         for C of S loop
            Point := Point or else C = '.';
         end loop;
         if Point then
            while S (Last) = '0' loop
               Last := Last - 1;
            end loop;
            if S (Last) = '.' then
               Last := Last - 1;
            end if;
         end if;
         return S (S'First .. Last);
      end Strip;
      Sci : String (1 .. 40);
      E_Pos : Natural := 0;
      Expo : Integer;
   begin
      if not Is_Finite (X) then
         return (if X > 0.0 then "inf" elsif X < 0.0 then "-inf" else "nan");
      elsif X = 0.0 then
         return "0";
      end if;
      Ada.Long_Float_Text_IO.Put (Sci, X, Aft => 8, Exp => 4);
      for I in Sci'Range loop
         if Sci (I) = 'E' then
            E_Pos := I;
         end if;
      end loop;
      Expo := Integer'Value (Sci (E_Pos + 1 .. Sci'Last));
      if Expo = 8 then  --  no digit after the point: round to an integer, ties to even as printf
         return Strip (Fixed_Image (Long_Float'Unbiased_Rounding (X), 1));
      elsif Expo >= -4 and then Expo < 8 then
         return Strip (Fixed_Image (X, 8 - Expo));
      end if;
      declare
         Mant : constant String := Strip (Fixed_Image (Long_Float'Value (Sci (1 .. E_Pos - 1)), 8));
         A : constant Natural := abs Expo;
         Digits_Text : constant String := Integer'Image (A);
         D : constant String := Digits_Text (Digits_Text'First + 1 .. Digits_Text'Last);
      begin
         return Mant & (if Expo < 0 then "e-" else "e+") & (if A < 10 then "0" else "") & D;
      end;
   end Image_G9;

   --  ---- results file
   use Ada.Streams;
   File : Stream_IO.File_Type;
   File_Path : Name_Access;
   Buffer : Stream_Element_Array (1 .. 65_536);
   Used : Stream_Element_Offset := 0;

   procedure Flush_Buffer is
   begin
      if Used > 0 then
         Stream_IO.Write (File, Buffer (1 .. Used));
         Used := 0;
      end if;
   exception
      when Stream_IO.Device_Error | Stream_IO.Use_Error =>
         Fail (2, "error: cannot write the results file");
   end Flush_Buffer;

   procedure Put_Byte (B : Interfaces.Unsigned_8) is
   begin
      if Used = Buffer'Last then
         Flush_Buffer;
      end if;
      Used := Used + 1;
      Buffer (Used) := Stream_Element (B);
   end Put_Byte;

   Final_Path : Name_Access;

   procedure Open_Results (Path : String) is
   begin
      Final_Path := new String'(Path);
      File_Path := new String'(Path & ".tmp");
      Stream_IO.Create (File, Stream_IO.Out_File, File_Path.all);
   exception
      when Stream_IO.Name_Error | Stream_IO.Use_Error =>
         Fail (2, "error: cannot write " & File_Path.all);
   end Open_Results;

   procedure Close_Results is
   begin
      begin
         Flush_Buffer;
         Stream_IO.Close (File);
      exception
         when Stream_IO.Device_Error | Stream_IO.Use_Error =>
            Fail (2, "error: cannot write " & File_Path.all);
      end;
      begin
         if Ada.Directories.Exists (Final_Path.all) then
            Ada.Directories.Delete_File (Final_Path.all);
         end if;
         Ada.Directories.Rename (File_Path.all, Final_Path.all);
      exception
         when Ada.Directories.Name_Error | Ada.Directories.Use_Error =>
            Fail (2, "error: cannot rename " & File_Path.all & " to " & Final_Path.all);
      end;
   end Close_Results;

   procedure Discard_Results is
   begin
      if Stream_IO.Is_Open (File) then
         Stream_IO.Close (File);
      end if;
      if File_Path /= null and then Ada.Directories.Exists (File_Path.all) then
         Ada.Directories.Delete_File (File_Path.all);
      end if;
   exception
      when others =>
         null;  --  best effort: the program is failing already
   end Discard_Results;

   procedure Put_U8 (V : Interfaces.Unsigned_8) is
   begin
      Put_Byte (V);
   end Put_U8;

   procedure Put_U32 (V : Interfaces.Unsigned_32) is
   begin
      for I in 0 .. 3 loop
         Put_Byte (Interfaces.Unsigned_8 (Interfaces.Shift_Right (V, 8 * I) and 16#FF#));
      end loop;
   end Put_U32;

   procedure Put_U64 (V : Interfaces.Unsigned_64) is
   begin
      for I in 0 .. 7 loop
         Put_Byte (Interfaces.Unsigned_8 (Interfaces.Shift_Right (V, 8 * I) and 16#FF#));
      end loop;
   end Put_U64;

   function Bits is new Ada.Unchecked_Conversion (Long_Float, Interfaces.Unsigned_64);

   procedure Put_F64 (X : Long_Float) is
   begin
      Put_U64 (Bits (X));
   end Put_F64;

   procedure Put_NaN is
   begin
      Put_U64 (16#7FF8_0000_0000_0000#);  --  the quiet NaN of IEEE 754 binary64
   end Put_NaN;

   procedure Put_Str (S : String) is
   begin
      Put_U32 (Interfaces.Unsigned_32 (S'Length));
      for C of S loop
         Put_Byte (Character'Pos (C));
      end loop;
   end Put_Str;

   procedure Put_Raw (S : String) is
   begin
      for C of S loop
         Put_Byte (Character'Pos (C));
      end loop;
   end Put_Raw;

   procedure Put_Count (V : Natural) is
   begin
      Put_U64 (Interfaces.Unsigned_64 (V));
   end Put_Count;

   procedure Put_Index (V : Natural) is
   begin
      Put_U32 (Interfaces.Unsigned_32 (V));
   end Put_Index;

   procedure Put_Flag (B : Boolean) is
   begin
      Put_Byte ((if B then 1 else 0));
   end Put_Flag;

   procedure Put_Tag (C : Character) is
   begin
      Put_Byte (Character'Pos (C));
   end Put_Tag;

   --  ---- bodies
   --  g(r) of a central body (SEMANTICS.md "Nominal states"; lincov/astro/gravity.py):
   --  point mass -mu r/|r|^3, plus J2 about the unit pole p:
   --  -(3/2) J2 mu R^2 / r^5 [ (1 - 5 z^2/r^2) r + 2 z p ],  z = r.p
   function Gravity (B : Celestial_Body; R : Vec3) return Vec3 is
      G : Vec3;
      Rn2 : constant Long_Float := R (1) * R (1) + R (2) * R (2) + R (3) * R (3);
      Rn : constant Long_Float := Sqrt (Rn2);
   begin
      for I in 1 .. 3 loop
         G (I) := -B.Mu * R (I) / (Rn2 * Rn);
      end loop;
      if B.J2_On then
         declare
            Z : constant Long_Float := R (1) * B.Pole (1) + R (2) * B.Pole (2) + R (3) * B.Pole (3);
            C : constant Long_Float := 1.5 * B.J2 * B.Mu * B.Radius * B.Radius;
            F : constant Long_Float := C / (Rn2 * Rn2 * Rn);
         begin
            for I in 1 .. 3 loop
               G (I) := G (I) - F * ((1.0 - 5.0 * Z * Z / Rn2) * R (I) + 2.0 * Z * B.Pole (I));
            end loop;
         end;
      end if;
      return G;
   end Gravity;

   --  cubic Hermite interpolant on [t0, t1] through (y0, dy0), (y1, dy1) (lincov/astro/propagation.py):
   --  y = (2s^3 - 3s^2 + 1) y0 + (s^3 - 2s^2 + s) h dy0 + (-2s^3 + 3s^2) y1 + (s^3 - s^2) h dy1
   function Hermite (T0, T1 : Long_Float; Y0, Dy0, Y1, Dy1 : Vec3; T : Long_Float) return Vec3 is
      H : constant Long_Float := T1 - T0;
      S : constant Long_Float := (T - T0) / H;
      S2 : constant Long_Float := S * S;
      S3 : constant Long_Float := S2 * S;
      H00 : constant Long_Float := 2.0 * S3 - 3.0 * S2 + 1.0;
      H10 : constant Long_Float := S3 - 2.0 * S2 + S;
      H01 : constant Long_Float := -2.0 * S3 + 3.0 * S2;
      H11 : constant Long_Float := S3 - S2;
      Y : Vec3;
   begin
      for I in 1 .. 3 loop
         Y (I) := H00 * Y0 (I) + H10 * H * Dy0 (I) + H01 * Y1 (I) + H11 * H * Dy1 (I);
      end loop;
      return Y;
   end Hermite;

   --  body-fixed -> inertial DCM R(t) = exp(skew(w) t) by Rodrigues (lincov/astro/rotation.py):
   --  R = I + sin(theta) K + (1 - cos(theta)) K K,  K = skew(w/|w|),  theta = |w| t
   function Body_To_Inertial (B : Celestial_Body; T : Long_Float) return Mat3 is
      Rate : constant Long_Float := Sqrt (B.W (1) * B.W (1) + B.W (2) * B.W (2) + B.W (3) * B.W (3));
      R, K, K2 : Mat3;
      S, C : Long_Float;
   begin
      for I in 1 .. 3 loop
         for J in 1 .. 3 loop
            R (I, J) := (if I = J then 1.0 else 0.0);
         end loop;
      end loop;
      if Rate = 0.0 then
         return R;
      end if;
      K := ((0.0, -(B.W (3) / Rate), B.W (2) / Rate),
            (B.W (3) / Rate, 0.0, -(B.W (1) / Rate)),
            (-(B.W (2) / Rate), B.W (1) / Rate, 0.0));
      for I in 1 .. 3 loop
         for J in 1 .. 3 loop
            K2 (I, J) := 0.0;
            for L in 1 .. 3 loop
               K2 (I, J) := K2 (I, J) + K (I, L) * K (L, J);
            end loop;
         end loop;
      end loop;
      S := Sin (Rate * T);
      C := Cos (Rate * T);
      for I in 1 .. 3 loop
         for J in 1 .. 3 loop
            R (I, J) := R (I, J) + S * K (I, J) + (1.0 - C) * K2 (I, J);
         end loop;
      end loop;
      return R;
   end Body_To_Inertial;

   function Cross (A, B : Vec3) return Vec3 is
     ((A (2) * B (3) - A (3) * B (2), A (3) * B (1) - A (1) * B (3), A (1) * B (2) - A (2) * B (1)));

   function Rotate (R : Mat3; X : Vec3) return Vec3 is
      Y : Vec3;
   begin
      for I in 1 .. 3 loop
         Y (I) := R (I, 1) * X (1) + R (I, 2) * X (2) + R (I, 3) * X (3);
      end loop;
      return Y;
   end Rotate;

   --  ---- orbiter (thesis 2.3.1, figure 4-24; lincov/astro/propagation.py rk4_orbit)
   procedure Orbit_Step (O : in out Orbit; H : Long_Float) is
      X, K2r, K2v, K3r, K3v, K4r, K4v : Vec3;
   begin
      for I in 1 .. 3 loop
         K2r (I) := O.V0 (I) + 0.5 * H * O.A0 (I);
         X (I) := O.R0 (I) + 0.5 * H * O.V0 (I);
      end loop;
      K2v := Gravity (O.Center, X);
      for I in 1 .. 3 loop
         K3r (I) := O.V0 (I) + 0.5 * H * K2v (I);
         X (I) := O.R0 (I) + 0.5 * H * K2r (I);
      end loop;
      K3v := Gravity (O.Center, X);
      for I in 1 .. 3 loop
         K4r (I) := O.V0 (I) + H * K3v (I);
         X (I) := O.R0 (I) + H * K3r (I);
      end loop;
      K4v := Gravity (O.Center, X);
      for I in 1 .. 3 loop
         O.R1 (I) := O.R0 (I) + H / 6.0 * (O.V0 (I) + 2.0 * K2r (I) + 2.0 * K3r (I) + K4r (I));
         O.V1 (I) := O.V0 (I) + H / 6.0 * (O.A0 (I) + 2.0 * K2v (I) + 2.0 * K3v (I) + K4v (I));
      end loop;
      O.A1 := Gravity (O.Center, O.R1);
   end Orbit_Step;

   procedure Orbit_Advance (O : in out Orbit) is
   begin
      O.R0 := O.R1;
      O.V0 := O.V1;
      O.A0 := O.A1;
   end Orbit_Advance;

   --  nominal state at a stage of the step [t0, t1]: 0 start, 1 inside (Hermite), 2 end
   procedure Orbit_At (O : Orbit; Stage : Natural; T0, T1, T : Long_Float; R, V, A : out Vec3) is
   begin
      if Stage = 0 then
         R := O.R0;
         V := O.V0;
         A := O.A0;
      elsif Stage = 2 then
         R := O.R1;
         V := O.V1;
         A := O.A1;
      else
         R := Hermite (T0, T1, O.R0, O.V0, O.R1, O.V1, T);
         V := Hermite (T0, T1, O.V0, O.A0, O.V1, O.A1, T);
         A := Gravity (O.Center, R);
      end if;
   end Orbit_At;

   --  ---- tabulated trajectory (thesis 4.4.2): r Hermite of (r, v), v Hermite of (v, a),
   --  a linear; times clamped
   procedure Table_Read (Tb : in out Table; Path : String; Expected : Positive) is
      F : Ada.Text_IO.File_Type;
      Row : Natural := 0;
   begin
      begin
         Ada.Text_IO.Open (F, Ada.Text_IO.In_File, Path);
      exception
         when Ada.Text_IO.Name_Error | Ada.Text_IO.Use_Error =>
            Fail (2, "error: cannot open trajectory file " & Path);
      end;
      Tb.N := Expected;
      Tb.K := 0;
      Tb.T := new Real_Array (0 .. Expected - 1);
      Tb.R := new Vec3_Array (0 .. Expected - 1);
      Tb.V := new Vec3_Array (0 .. Expected - 1);
      Tb.A := new Vec3_Array (0 .. Expected - 1);
      while not Ada.Text_IO.End_Of_File (F) loop
         declare
            Line : constant String := Ada.Text_IO.Get_Line (F);
            X : array (0 .. 9) of Long_Float;
            Last : Natural := Line'First - 1;
         begin
            if Line'Length > 0 and then Line (Line'First) /= '#' then
               for C in X'Range loop
                  begin
                     Ada.Long_Float_Text_IO.Get (Line (Last + 1 .. Line'Last), X (C), Last);
                  exception
                     when Ada.Text_IO.Data_Error | Ada.Text_IO.End_Error =>
                        Ada.Text_IO.Close (F);
                        Fail (2, "error: " & Path & ": row" & Natural'Image (Row + 1)
                              & " has fewer than 10 numbers");
                  end;
               end loop;
               if Row >= Expected then
                  Ada.Text_IO.Close (F);
                  Fail (2, "error: " & Path & " has more than" & Natural'Image (Expected) & " rows");
               end if;
               for C in X'Range loop
                  if not Is_Finite (X (C)) then
                     Ada.Text_IO.Close (F);
                     Fail (2, "error: " & Path & ": row" & Natural'Image (Row + 1) & " has a value that is not finite");
                  end if;
               end loop;
               if Row > 0 and then not (X (0) > Tb.T (Row - 1)) then
                  Ada.Text_IO.Close (F);
                  Fail (2, "error: " & Path & ": row" & Natural'Image (Row + 1) & ": time" & Long_Float'Image (X (0))
                        & " s is not after the previous row's" & Long_Float'Image (Tb.T (Row - 1))
                        & " s (times must increase)");
               end if;
               Tb.T (Row) := X (0);
               Tb.R (Row) := (X (1), X (2), X (3));
               Tb.V (Row) := (X (4), X (5), X (6));
               Tb.A (Row) := (X (7), X (8), X (9));
               Row := Row + 1;
            end if;
         end;
      end loop;
      Ada.Text_IO.Close (F);
      if Row /= Expected then
         Fail (2, "error: " & Path & " has" & Natural'Image (Row) & " rows, expected" & Natural'Image (Expected));
      end if;
   end Table_Read;

   procedure Table_At (Tb : in out Table; T : Long_Float; R, V, A : out Vec3) is
      K : Natural := Tb.K;
      Tc : Long_Float := T;
      S : Long_Float;
   begin
      if Tc < Tb.T (0) then
         Tc := Tb.T (0);
      end if;
      if Tc > Tb.T (Tb.N - 1) then
         Tc := Tb.T (Tb.N - 1);
      end if;
      --  K: the largest index with t(K) <= t, capped to n - 2 (lincov/astro/propagation.py bracket)
      while K > 0 and then Tb.T (K) > Tc loop
         K := K - 1;
      end loop;
      while K + 1 < Tb.N - 1 and then Tb.T (K + 1) <= Tc loop
         K := K + 1;
      end loop;
      Tb.K := K;
      R := Hermite (Tb.T (K), Tb.T (K + 1), Tb.R (K), Tb.V (K), Tb.R (K + 1), Tb.V (K + 1), Tc);
      V := Hermite (Tb.T (K), Tb.T (K + 1), Tb.V (K), Tb.A (K), Tb.V (K + 1), Tb.A (K + 1), Tc);
      S := (Tc - Tb.T (K)) / (Tb.T (K + 1) - Tb.T (K));
      for I in 1 .. 3 loop
         A (I) := (1.0 - S) * Tb.A (K) (I) + S * Tb.A (K + 1) (I);
      end loop;
   end Table_At;

   --  ---- PSD check (SEMANTICS.md "Output"): on the correlation form E_ij / sqrt(d_i d_j)
   --  of the states with d_i > 0, the smallest eigenvalue must be >= -1e-8.  Gershgorin's
   --  discs or else a Cholesky factorization of C + 1e-8 I prove it cheaply; only when both
   --  fail does a cyclic Jacobi eigenvalue routine find the eigenvalue and its vector.
   --  sum over K in 1 .. Count of A (I, K) * A (J, K), four partial sums (independent
   --  chains for the pipeline), combined as (s0 + s1) + (s2 + s3): the C target's dot
   function Row_Dot (A : Matrix; I, J : Positive; Count : Natural) return Long_Float is
      S0, S1, S2, S3 : Long_Float := 0.0;
      K : Positive := 1;
   begin
      while K + 3 <= Count loop
         S0 := S0 + A (I, K) * A (J, K);
         S1 := S1 + A (I, K + 1) * A (J, K + 1);
         S2 := S2 + A (I, K + 2) * A (J, K + 2);
         S3 := S3 + A (I, K + 3) * A (J, K + 3);
         K := K + 4;
      end loop;
      while K <= Count loop
         S0 := S0 + A (I, K) * A (J, K);
         K := K + 1;
      end loop;
      return (S0 + S1) + (S2 + S3);
   end Row_Dot;

   function Cholesky_Shifted (Cw : in out Matrix) return Boolean is
      D : Long_Float;
   begin
      for J in Cw'Range (1) loop
         D := Cw (J, J) + 1.0E-08 - Row_Dot (Cw, J, J, J - 1);
         if not (D > 0.0) then
            return False;
         end if;
         D := Sqrt (D);
         Cw (J, J) := D;
         for I in J + 1 .. Cw'Last (1) loop
            Cw (I, J) := (Cw (I, J) - Row_Dot (Cw, I, J, J - 1)) / D;
         end loop;
      end loop;
      return True;
   end Cholesky_Shifted;

   --  Gershgorin: every eigenvalue of C lies within |C_ij| row sums of a diagonal 1,
   --  so 1 - sum_j/=i |C_ij| >= -1e-8 on every row proves it in O(n^2)
   function Gershgorin (Cw : Matrix) return Boolean is
      R : Long_Float;
   begin
      for I in Cw'Range (1) loop
         R := 0.0;
         for J in Cw'Range (2) loop
            if J /= I then
               R := R + abs Cw (I, J);
            end if;
         end loop;
         if Cw (I, I) - R < -1.0E-08 then
            return False;
         end if;
      end loop;
      return True;
   end Gershgorin;

   --  cyclic Jacobi (Golub & Van Loan, Matrix Computations, 4th ed., alg. 8.5.3):
   --  eigenvalues on the diagonal of Cw, eigenvectors in the columns of Vw
   procedure Jacobi (Cw, Vw : in out Matrix) is
      M : constant Natural := Cw'Length (1);
      Off, Tot, Apq, Theta, Tt, C, S, A, B : Long_Float;
   begin
      for I in 1 .. M loop
         for J in 1 .. M loop
            Vw (I, J) := (if I = J then 1.0 else 0.0);
         end loop;
      end loop;
      for Sweep in 1 .. 100 loop
         Off := 0.0;
         Tot := 0.0;
         for I in 1 .. M loop
            for J in 1 .. M loop
               Tot := Tot + Cw (I, J) * Cw (I, J);
               if I /= J then
                  Off := Off + Cw (I, J) * Cw (I, J);
               end if;
            end loop;
         end loop;
         exit when Off <= 1.0E-30 * Tot;
         for I in 1 .. M - 1 loop
            for J in I + 1 .. M loop
               Apq := Cw (I, J);
               if Apq /= 0.0 then
                  Theta := (Cw (J, J) - Cw (I, I)) / (2.0 * Apq);
                  Tt := (if Theta >= 0.0 then 1.0 else -1.0) / (abs Theta + Sqrt (Theta * Theta + 1.0));
                  C := 1.0 / Sqrt (Tt * Tt + 1.0);
                  S := Tt * C;
                  for K in 1 .. M loop
                     A := Cw (K, I);
                     B := Cw (K, J);
                     Cw (K, I) := C * A - S * B;
                     Cw (K, J) := S * A + C * B;
                  end loop;
                  for K in 1 .. M loop
                     A := Cw (I, K);
                     B := Cw (J, K);
                     Cw (I, K) := C * A - S * B;
                     Cw (J, K) := S * A + C * B;
                  end loop;
                  for K in 1 .. M loop
                     A := Vw (K, I);
                     B := Vw (K, J);
                     Vw (K, I) := C * A - S * B;
                     Vw (K, J) := S * A + C * B;
                  end loop;
               end if;
            end loop;
         end loop;
      end loop;
   end Jacobi;

   type Matrix_Access is access Matrix;
   procedure Free is new Ada.Unchecked_Deallocation (Matrix, Matrix_Access);
   Work_C, Work_V : Matrix_Access;

   function Failing_State
     (E : Matrix; State_Group, Group_First, Group_Last : Index_Array) return Natural
   is
      N : constant Natural := E'Length (1);
      Keep : Index_Array (1 .. N) := (others => 1);
      M : Natural := 0;
      Worst : Natural := 0;
      Worst_Ratio : Long_Float := 0.0;
      Dmax, Ratio : Long_Float;
      G : Positive;
   begin
      for I in 1 .. N loop
         for J in 1 .. N loop
            if not Is_Finite (E (I, J)) then
               return I;
            end if;
         end loop;
      end loop;
      for I in 1 .. N loop
         Dmax := Long_Float'First;
         G := State_Group (I);
         for J in Group_First (G) .. Group_Last (G) loop
            if E (J, J) > Dmax then
               Dmax := E (J, J);
            end if;
         end loop;
         --  no d_i < -1e-12 max(d over the group of i); name the worst d_i / max
         if E (I, I) < -1.0E-12 * Dmax then
            Ratio := E (I, I) / (if Dmax > 0.0 then Dmax else 1.0);
            if Worst = 0 or else Ratio < Worst_Ratio then
               Worst := I;
               Worst_Ratio := Ratio;
            end if;
         end if;
         if E (I, I) > 0.0 then
            M := M + 1;
            Keep (M) := I;
         end if;
      end loop;
      if Worst > 0 then
         return Worst;
      end if;
      if M = 0 then
         return 0;
      end if;
      --  the work matrices live on the heap (n x n may exceed the stack), kept between calls
      if Work_C = null or else Work_C'Length (1) /= M then
         Free (Work_C);
         Free (Work_V);
         Work_C := new Matrix (1 .. M, 1 .. M);
         Work_V := new Matrix (1 .. M, 1 .. M);
      end if;
      declare
         Cw : Matrix renames Work_C.all;
         Vw : Matrix renames Work_V.all;
         Kmin, Imax : Positive := 1;
         --  E_ij s_i s_j with s_i = 1 / sqrt(d_i), as the numpy engine forms it
         procedure Correlation is
            S : array (1 .. M) of Long_Float;
         begin
            for I in 1 .. M loop
               S (I) := 1.0 / Sqrt (E (Keep (I), Keep (I)));
            end loop;
            for I in 1 .. M loop
               for J in 1 .. M loop
                  Cw (I, J) := E (Keep (I), Keep (J)) * S (I) * S (J);
               end loop;
            end loop;
         end Correlation;
      begin
         Correlation;
         if Gershgorin (Cw) or else Cholesky_Shifted (Cw) then
            return 0;
         end if;
         Correlation;
         Jacobi (Cw, Vw);
         for I in 2 .. M loop
            if Cw (I, I) < Cw (Kmin, Kmin) then
               Kmin := I;
            end if;
         end loop;
         if Cw (Kmin, Kmin) >= -1.0E-08 then
            return 0;
         end if;
         for I in 2 .. M loop
            if abs Vw (I, Kmin) > abs Vw (Imax, Kmin) then
               Imax := I;
            end if;
         end loop;
         return Keep (Imax);
      end;
   end Failing_State;

   function Program_Directory return String is
      Name : constant String := Ada.Command_Line.Command_Name;
   begin
      for I in reverse Name'Range loop
         if Name (I) = '/' then
            return Name (Name'First .. I - 1);
         end if;
      end loop;
      return ".";
   end Program_Directory;

   function Atan2 (Y, X : Long_Float) return Long_Float is
     (if X = 0.0 and then Y = 0.0 then 0.0 else Ada.Numerics.Long_Elementary_Functions.Arctan (Y, X));

   procedure Rank_K_Symmetric (A : in out Matrix; Stop : Positive; G, M : Matrix; Termwise : Boolean) is
      W : constant := 32;  --  columns a chunk, held in Acc over the terms (one row at a time; the C
      --  runtime's rank_k.c takes four): each entry's terms in the same order, so the same numbers.
      --  A chunk starts at the first column of its row's square of W x W on the diagonal, so it
      --  also writes the square's entries left of the diagonal; a chunk right of the square stores
      --  its transpose too, and the squares are computed whole and (unless Termwise: M = -G, so
      --  each square's halves come out equal as they are) mirrored at the end: the lower triangle
      --  is the upper one's mirror image, bit for bit
      N : constant Natural := A'Length (2);
      Full : constant Natural := N - N mod W;
      Acc : Real_Array (0 .. W - 1);
      J, D : Positive;
      X : Long_Float;
      --  the language's checks are off in the loops (they kept GNAT from vectorizing them, 8x
      --  slower); the shapes they rely on are checked once here
      pragma Suppress (All_Checks);
   begin
      if A'First (1) /= 1 or else A'First (2) /= 1 or else A'Length (1) /= N
        or else G'First (1) /= 1 or else G'First (2) /= 1 or else G'Length (2) /= N
        or else M'First (1) /= 1 or else M'First (2) /= 1 or else M'Length (2) /= N
        or else Stop - 1 > G'Length (1) or else Stop - 1 > M'Length (1)
      then
         raise Constraint_Error with "Rank_K_Symmetric: the matrices' shapes do not match";
      end if;
      for I in 1 .. N loop
         D := ((I - 1) / W) * W + 1;
         J := D;
         while J + W - 1 <= Full loop
            for K in 0 .. W - 1 loop
               Acc (K) := A (I, J + K);
            end loop;
            for L in 1 .. Stop - 1 loop
               X := G (L, I);
               for K in 0 .. W - 1 loop
                  Acc (K) := Acc (K) + X * M (L, J + K);
               end loop;
            end loop;
            for K in 0 .. W - 1 loop
               A (I, J + K) := Acc (K);
            end loop;
            if J /= D then
               for K in 0 .. W - 1 loop
                  A (J + K, I) := Acc (K);
               end loop;
            end if;
            J := J + W;
         end loop;
         for K in (if I <= Full then Full + 1 else D) .. N loop
            X := A (I, K);
            for L in 1 .. Stop - 1 loop
               X := X + G (L, I) * M (L, K);
            end loop;
            A (I, K) := X;
            if I <= Full then
               A (K, I) := X;
            end if;
         end loop;
      end loop;
      D := 1;
      while not Termwise and then D <= N loop  --  each square's lower triangle := its upper one
         for I in D + 1 .. Integer'Min (D + W - 1, N) loop
            for K in D .. I - 1 loop
               A (I, K) := A (K, I);
            end loop;
         end loop;
         D := D + W;
      end loop;
   end Rank_K_Symmetric;

   procedure Rows_Times (Y : in out Matrix; Row : Positive; X : Matrix; Idx : Index_Array; B : Real_Array; Stop : Positive) is
      C : Positive;
      W : Long_Float;
   begin
      for I in Y'Range (2) loop
         Y (Row, I) := 0.0;
      end loop;
      for Q in 0 .. Stop - 2 loop
         C := Idx (Idx'First + Q);
         W := B (B'First + Q);
         for I in Y'Range (2) loop
            Y (Row, I) := Y (Row, I) + X (C, I) * W;
         end loop;
      end loop;
   end Rows_Times;

   procedure Block_Rows_Combine (Y : in out Matrix; Stop : Positive; C, X : Matrix; Lower : Boolean) is
      W : Long_Float;
      pragma Suppress (All_Checks);  --  the shapes are checked once here
   begin
      if Y'First (1) /= 1 or else Y'First (2) /= 1 or else X'First (1) /= 1 or else X'First (2) /= 1
        or else C'First (1) /= 1 or else C'First (2) /= 1 or else Y'Length (2) /= X'Length (2)
        or else Stop - 1 > Y'Length (1) or else Stop - 1 > X'Length (1)
        or else Stop - 1 > C'Length (1) or else Stop - 1 > C'Length (2)
      then
         raise Constraint_Error with "Block_Rows_Combine: the matrices' shapes do not match";
      end if;
      for R in 1 .. Stop - 1 loop
         for J in Y'Range (2) loop
            Y (R, J) := 0.0;
         end loop;
         for M in 1 .. (if Lower then R else Stop - 1) loop
            W := C (R, M);
            for J in Y'Range (2) loop
               Y (R, J) := Y (R, J) + W * X (M, J);
            end loop;
         end loop;
      end loop;
   end Block_Rows_Combine;

end Lincov_Runtime;
